# Table of contents, in the paper's order. Sections are added as their code lands.
format: jb-book
root: book/intro
parts:
  - caption: Background
    chapters:
      - file: book/background/constraint_manifolds
      - file: book/background/diffusion
      - file: book/background/intrinsic_dimension
  - caption: Results
    chapters:
      - file: book/results/intrinsic_dimension
        sections:
          - file: book/results/intrinsic_dimension_ur5
          - file: book/results/intrinsic_dimension_panda
