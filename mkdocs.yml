site_name: hri-sim
site_description: >-
  Physics-simulated humanoid-head experiments for human-robot interaction research:
  mixed-integer MPC of eye contact, a MuJoCo head with eyelids, synthetic participants.
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - content.code.copy
    - navigation.footer
    - navigation.top
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

# The image scripts and the site's hook are not pages.
exclude_docs: |
  hooks/
  scripts/

hooks:
  - docs/hooks/repository_files.py
  - docs/hooks/table_pipes.py

markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

plugins:
  - search
  # The API reference (docs/reference.md), from the docstrings.
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 3
            members_order: source
            show_if_no_docstring: false

# A link to a missing page or file, or to a heading that is not there, fails the strict build.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Set up and go: getting-started.md
  - A session: sessions.md
  - Camera perception: perception.md
  - Recordings: recordings.md
  - A simulated study: studies.md
  - Planning a study (power): power.md
  - Studies on a cluster: cluster.md
  - Gaze policies: policies.md
  - The original logs: logs.md
  - Participants fitted to the logs: participants.md
  - The eye-contact model: model.md
  - The models (MJCF): bodies.md
  - How the head moves: motion.md
  - Environments: environments.md
  - Speed: speed.md
  - "Scenario I: the assistive robot": assist.md
  - From simulation to a real head: robots.md
  - Output folders, faults and stops: outputs.md
  - Architecture: architecture.md
  - API reference: reference.md
