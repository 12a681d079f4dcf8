# Table of contents: list only chapters that exist.
format: jb-book
root: book/intro
parts:
  - caption: "Using this book"
    chapters:
      - file: book/how_it_works
      - file: book/explorers
  - caption: "Part I: the adaptive notch (Kang & Kim)"
    chapters:
      - file: book/servo_loop
      - file: book/notch_design
      - file: book/estimation_filter
      - file: book/lms_convergence
      - file: book/theorem1
      - file: book/adaptive_notch
  - caption: "Part II: disturbance compensation by FXLMS (Kang)"
    chapters:
      - file: book/fxlms_setup
      - file: book/fxlms_theory
      - file: book/fxlms_cases
      - file: book/fxlms_normalised
      - file: book/fxlms_chirp
  - caption: "Part III: beyond the papers"
    chapters:
      - file: book/study_fleet
      - file: book/study_ppm
      - file: book/study_lambda_bias
      - file: book/study_drift
      - file: book/study_fxlms_map
      - file: book/ieej_drive
      - file: book/your_drive
      - file: book/beyond_summary
  - caption: "Reference"
    chapters:
      - file: book/api
