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

turbine:
  source: "sections 12.3, 12.4.4"
  compared: >-
    Figures 12.14-12.16 (increase per class, torque curves, fines, torque and power against speed) are
    figures whose data are lost; the statements of section 12.4.4 are compared. The thesis's fines
    differences are in mass fraction of the feed, as ours.
  checks:
    - kind: fines_difference
      option: 5 rpm
      baseline: no turbine
      value: 1 %
      tolerance: 0.25 %
      text: "about 1 % more fines are produced at 5 rpm compared to the case without turbine"
      source: "section 12.4.4, Figure 12.14"
    - kind: fines_difference
      option: 30 rpm
      baseline: no turbine
      value: -0.5 %
      tolerance: 0.25 %
      text: "0.5 % less fines are produced at 30 rpm compared to the case without turbine"
      source: "section 12.4.4, Figure 12.14"
    - kind: lowest_fines
      expected: 30 rpm
      text: "a minimum for the fines production is noticed at 30 rpm"
      source: "section 12.4.4, Figure 12.16"
    - kind: largest_power
      expected: 30 rpm, 40 rpm
      text: "highest values for power output are noticed at 30 and 40 rpm (maximum smoothed torque times speed)"
      source: "section 12.4.4, Figures 12.15, 12.16"
    - kind: statement
      text: "the best results against segregation were achieved with a cross flow turbine at low rotation speeds of 5 rpm"
      source: "section 12.3, Figures 12.3-12.5 (EDEM, M. Prenner)"
      compared: >-
        not by this study (it builds breakage matrices): segregation is the bunker's `segregation: dem` (README,
        section on segregation: the DEM of the filling and of the discharge through the outlet), run by
        `sintertwin run configs/plant/bunker_cycle.yaml --hours 2.5` with and without `--set
        bunker.segregation.turbine=true` (2 x 4000 spheres in a 0.35 m model, 462 s and 894 s on 2 cores shared
        with other runs). The thesis's Figure 12.2 (the classes of 16 mm and finer from about 80 % to 10 % of the
        discharge without the turbine) and Figure 12.5 (nearly constant with it) are not reproduced: by tenth of
        the discharge they go 70, 68, 67, 64, 62, 61, 56, 60, 64, 70 % without and 72, 67, 63, 63, 65, 63, 57,
        54, 62, 77 % with the turbine (the charge 65 %): the column over the outlet leaves first, the coarse in
        the middle, the fine corners last, a swing of about 15 points that the turbine does not flatten. The
        model is 7 coarse spheres wide and a quarter of its width deep, where the thesis's bunker was about 17
        upscaled particles wide and 1.7 widths deep
        (350 t, 8.5 m); a model of 20 000 spheres, 11 coarse ones wide, gives 59-68 % (README). A slice of the
        bunker as wide as the thesis's in coarse spheres (15 000 spheres, `slice: 3`, 0.86 m, one replicate, 56
        min) reproduces the direction without the turbine: fine inner and upper zones, coarse outer and bottom
        ones, and a discharge of 58, 65, 71, 73, 75, 59, 62, 65, 58, 55 % (the fine core first, the coarse rim
        last; a second seed 55, 63, 65, 73, 73, 64, 66, 63, 59, 60 %; with the thesis's 25/40/50 mm sizes 56,
        64, 73, 72, 67, 64, 67, 65, 57, 57 %), not the range
        (about 80 % to 10 %). Through the turbine (5 rpm at the plant, 8.3 rpm in the model, 62 min) the same
        slice discharges 67, 65, 69, 67, 69, 74, 64, 63, 53, 52 %: flatter in the first half, coarser at the end,
        not flattened, so Figure 12.5 is not reproduced; the model turbine throws the coarse particles to the
        walls (the pile's upper outer third 43 % fines).

shatter:
  source: "section 11.1"
  compared: >-
    Figure 11.3 (tests and simulations, PSD after the drop) and Figure 11.4 (deviation against particle
    count) are figures whose data are lost. Our PSD is compared with the material's own table at 37.3
    J/kg (the analytic model of the same drop, the breakage function of configs/materials/sinter_C.yaml),
    and the convergence is measured against the final mean and against that table.
  checks:
    - kind: analytic_fines
      option: 3.8 m
      tolerance: 0.25 %
      text: "the comparison of test and simulation results shows satisfying agreement (here: the material's table at 37.3 J/kg)"
      source: "section 11.1, Figure 11.3"
    - kind: converged_by
      option: 3.8 m
      value: 3000
      tolerance: 1
      text: "no significant change of simulation results is noticed over 3000 particles"
      source: "section 11.1, Figure 11.4"
