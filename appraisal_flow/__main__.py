import sys

from appraisal_flow.cli import main

sys.exit(main())
