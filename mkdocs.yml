site_name: ngt_fullcar
site_description: A high-speed railway car with Fluid Dynamic Absorbers in Exudyn, an FDA FMU, ride comfort
edit_uri: ""
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - content.code.copy
  palette:
    primary: blue grey
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
nav:
  - Home: index.md
  - Installation: install.md
  - The study: study.md
  - Results:
      - Table 5.2 and why we differ: results.md
  - Model:
      - The full car: model/fullcar.md
      - The car in 3-D: model/lateral.md
      - Wheel and rail profiles: model/profiles.md
      - The flexible car body: model/carbody.md
      - The FDA: model/fda.md
      - FDA variants: model/fda_variants.md
      - The scheduled FDA: model/scheduled_fda.md
      - The FDA as a yaw damper: model/yaw_fda.md
      - Track excitation and comfort: model/track_comfort.md
      - Linear analysis and design: model/linear.md
      - The FDA as an FMU: fmu.md
  - Studies:
      - Table 5.2 runs: studies/table52.md
      - Quarter cars: studies/quarter_cars.md
      - Design method and sensitivity: studies/design_sensitivity.md
      - FDA variants and the flexible car body: studies/variants_flexible.md
      - Robust optimization: studies/optimization.md
      - The active FDA, searched in the time domain: studies/active_robust.md
      - Hunting stability: studies/stability.md
      - The yaw FDA study: studies/yaw_fda.md
  - Performance: performance.md
  - Reliability: reliability.md
  - Command line: cli.md
  - Architecture: architecture.md
  - Development and tests: development.md
  - API:
      - Reference numbers: api/reference.md
      - Parameters: api/parameters.md
      - FDA: api/fda.md
      - Vehicle description: api/vehicle.md
      - Run specs: api/spec.md
      - One run: api/simulate.md
      - Many runs: api/runner.md
      - Track: api/track.md
      - Comfort: api/comfort.md
      - Linear and design: api/linear.md
      - Wheel-rail contact and stability: api/lateral.md
      - Exudyn models: api/model.md
      - Studies: api/studies.md
      - Rendering: api/render.md
      - Errors and constants: api/errors.md
