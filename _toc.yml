# Table of contents, in the paper's order. Sections are added as their code lands.
format: jb-book
root: book/intro
