site_name: graspopt
site_description: Optimisation-centric grasp analysis for the Modular Dextrous Hand
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks.py
  make_figures.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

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
  - mkdocs-jupyter:
      execute: false
      include: ["*.ipynb"]
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_source: false
            members_order: source
            show_if_no_docstring: true
            heading_level: 2
            filters: ["!^_"]
            merge_init_into_class: true
            show_submodules: false

hooks:
  - docs/hooks.py

nav:
  - Home: index.md
  - Guide:
      - Solvers: guide/solvers.md
      - Geometry: guide/geometry.md
      - Maximal inscribed circle: guide/mic.md
      - Closure: guide/closure.md
      - Hand: guide/hand.md
      - Forces and torques: guide/forces.md
      - Withstand: guide/withstand.md
      - Planning: guide/planning.md
      - Pipeline: guide/pipeline.md
      - Meshes: guide/mesh.md
      - Simulation: guide/simulation.md
      - Command line: guide/cli.md
      - Notebooks: guide/notebooks.md
  - Tutorials:
      - Grasp selection: notebooks/grasp_selection.ipynb
      - Which wrenches: notebooks/which_wrenches.ipynb
      - Path planning: notebooks/path_planning.ipynb
  - Contracts:
      - Solvers: solvers.md
      - Objects and the MIC: mic.md
      - Closure and the hand: contract_closure_hand.md
      - Forces, withstand, pipeline: contract_forces_withstand_pipeline.md
      - Planning: planning.md
      - Meshes: mesh.md
      - Simulation: sim.md
      - Architecture: architecture.md
      - The thesis: thesis.md
  - API reference:
      - reference/index.md
      - graspopt.solvers: reference/solvers.md
      - graspopt.geometry: reference/geometry.md
      - graspopt.mic: reference/mic.md
      - graspopt.contacts: reference/contacts.md
      - graspopt.closure: reference/closure.md
      - graspopt.hand: reference/hand.md
      - graspopt.forces: reference/forces.md
      - graspopt.withstand: reference/withstand.md
      - graspopt.planning: reference/planning.md
      - graspopt.batch: reference/batch.md
      - graspopt.pipeline: reference/pipeline.md
      - graspopt.pipeline3d: reference/pipeline3d.md
      - graspopt.sim: reference/sim.md
      - graspopt.bench: reference/bench.md
      - graspopt.plot: reference/plot.md
      - graspopt.plot3d: reference/plot3d.md
      - graspopt.data: reference/data.md
      - graspopt.errors: reference/errors.md
      - graspopt.cli: reference/cli.md
