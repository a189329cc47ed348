# The documentation site: `make docs` builds it into site/ (strict), `make serve-docs` serves it on 127.0.0.1.
site_name: pcslab
site_description: In silico mechanobiology of porous collagen scaffolds
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  _ext/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default

nav:
  - Home: index.md
  - Tutorials:
      - tutorials/index.md
      - The nominal cell case: tutorials/01_nominal_cells.ipynb
      - Compression and the factor 2: tutorials/02_compression_factor_two.ipynb
      - A sweep: tutorials/03_sweep.ipynb
      - An optimisation: tutorials/04_optimisation.ipynb
      - Large strain: tutorials/05_large_strain.ipynb
  - Conventions: conventions.md
  - Validation: validation.md
  - Benchmarks: benchmarks.md
  - API reference:
      - api/index.md
      - Geometry: api/geometry.md
      - Mesh: api/mesh.md
      - Model: api/model.md
      - Finite elements: api/fem.md
      - Studies: api/studies.md
      - Errors, output, references: api/support.md

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

hooks:
  - docs/_ext/hooks.py

plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
            extensions:
              - docs/_ext/sphinx_roles.py
              - griffe_pydantic:
                  schema: false
