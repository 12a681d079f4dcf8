# Table of contents: list only chapters that exist.
format: jb-book
root: book/intro
parts:
  - caption: "Part I: the adaptive notch (Kang & Kim)"
    chapters:
      - file: book/servo_loop
