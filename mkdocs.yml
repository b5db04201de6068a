site_name: locodyn
site_description: Locomotion dynamics of bio-inspired mobile multibody systems
repo_name: locodyn
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

nav:
  - Getting started: index.md
  - Conventions: conventions.md
  - Capabilities:
      - Locomotion dynamics: locomotion.md
      - "Rigid-body dynamics and export": dynamics.md
      - Architecture: architecture.md
      - Ground contact: ground.md
      - "Swimming: added mass and drag": fluid.md
      - "Swimming: Lighthill's tail force": lighthill.md
      - "Swimming at low Reynolds number": viscous.md
      - Kinematic constraints: constraints.md
      - "Cosserat rods: continuous bodies": cosserat.md
      - Scenarios: scenarios.md
      - Browser viewer: viewer.md
      - "Export: URDF and MJCF": export.md
  - API reference:
      - Overview: api/index.md
      - locodyn: api/locodyn.md
      - locodyn.forces: api/forces.md
      - locodyn.fluid: api/fluid.md
      - locodyn.gaits: api/gaits.md
      - locodyn.constraints: api/constraints.md
      - locodyn.cosserat: api/cosserat.md
      - locodyn.engine: api/engine.md
      - locodyn.symbolic: api/symbolic.md
      - Scenarios and viewer: api/scenarios.md
  - Gallery: gallery.md

# docs/gallery.py (the script that rebuilds the gallery) is not a page
exclude_docs: |
  gallery.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            # Sphinx roles (:func:`x`) as inline code; `locodyn.rnea` the function, not its module
            extensions:
              - tools/griffe_docs.py:SphinxRoles
              - tools/griffe_docs.py:ShadowedModules
            docstring_style: google
            docstring_options:
              # the code gives shapes, frames and units in the prose, not as annotations
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: false
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
