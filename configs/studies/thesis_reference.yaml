# The thesis's statements that the studies of this folder check (one entry per study; `sintertwin schema
# study` lists the check kinds). Numbers are the thesis's; where its figures' data are lost, the entry
# says what is compared instead (`compared`).
conveying:
  source: "sections 7.2, 11.2, 11.3"
  compared: >-
    The thesis's per-class increases (Figures 7.7, 11.7 and 11.9) are figures whose data are lost; only
    its statements in the text are compared by number. Our per-class increases with their standard
    deviations over replicates are in the tables above.
  checks:
    - kind: fines_ratio
      option: FlowScrape
      baseline: chute
      value: 0.5
      tolerance: 0.1
      text: "50 % less fine material was produced during the transfer with the FlowScrape compared to the transfer with a conventional chute"
      source: "section 7.2, sinter B 31.5-50 mm, 6 and 5 trials"
    - kind: lowest_fines
      expected: FlowScrape
      text: "the FlowScrape makes less fines than the conventional chute"
      source: "section 7.2"
    - kind: lowest_breakage
      expected: FlowScrape
      text: "the significant difference in the increases and decreases of mass fractions proves that less particle breakage occurs during transfer with the FlowScrape"
      source: "section 7.2, Figure 7.7"
    - kind: statement
      text: "satisfying agreement of test and simulation results; for the fines (< 6.3 mm) a very good agreement"
      source: "sections 11.2, 11.3, Figures 11.7 and 11.9"
      compared: "the figures' data are lost: the measured fines increase per device is not given in numbers, only the 50 % statement above"
