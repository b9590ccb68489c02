- id: gesturelab-validate
  name: gesturelab validate
  description: Check gesture takes (.gst) for human plausibility.
  entry: validate
  language: python
  files: \.gst$
  require_serial: false
