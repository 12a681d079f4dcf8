# Table of contents: list only chapters that exist.  The parts' chapters are numbered
# (depth 1: chapters only, continuously across parts), and figures and exercises with
# them (numfig_secnum_depth in _config.yml): Fig. 3.2 is chapter 3's second figure.
format: jb-book
root: book/intro
parts:
  - caption: "Using this book"
    chapters:
      - file: book/how_it_works
      - file: book/explorers
  - caption: "Part I: the adaptive notch (Kang & Kim)"
    numbered: 1
    chapters:
      - file: book/servo_loop
      - file: book/notch_design
      - file: book/estimation_filter
      - file: book/lms_convergence
      - file: book/theorem1
      - file: book/adaptive_notch
  - caption: "Part II: disturbance compensation by FXLMS (Kang)"
    numbered: 1
    chapters:
      - file: book/fxlms_setup
      - file: book/fxlms_theory
      - file: book/fxlms_cases
      - file: book/fxlms_normalised
      - file: book/fxlms_chirp
  - caption: "Part III: beyond the papers"
    numbered: 1
    chapters:
      - file: book/study_fleet
      - file: book/study_ppm
      - file: book/study_lambda_bias
      - file: book/study_drift
      - file: book/study_fxlms_map
      - file: book/ieej_drive
      - file: book/your_drive
      - file: book/fixed_point
      - file: book/beyond_summary
  - caption: "Reference"
    chapters:
      - file: book/api
