- id: nwaymorph-validate
  name: nwaymorph validate (rig JSON)
  description: Check N-way morphing rig files against the nwaymorph_fmt format.
  entry: nwaymorph validate
  language: python
  files: '(\.nwaymorph\.json|\.rig\.json|(^|/)rigs/.*\.json)$'
  types: [json]
- id: nwaymorph-validate-svg
  name: nwaymorph validate (SVG with embedded rig)
  description: Check the rig embedded in SVG drawings.
  entry: nwaymorph validate
  language: python
  files: '\.svg$'
  stages: [manual]
