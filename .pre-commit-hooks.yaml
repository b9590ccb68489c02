- id: gesturelab-validate
  name: gesturelab validate
  description: Check gesture takes (.gst) and motion capture clips (.bvh) for human plausibility.
  entry: validate
  language: python
  files: \.(gst|bvh)$
  require_serial: false
