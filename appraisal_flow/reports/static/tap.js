slider.value = Math.min(slider.end, Math.max(slider.start, Math.round(cb_obj.x)))
