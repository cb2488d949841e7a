# replaces: graphs/demo.yaml
# found: an int or float tag on an empty value (name: !!int) made the reader raise IndexError
# in PyYAML's int constructor, a traceback from validate
name: !!int
