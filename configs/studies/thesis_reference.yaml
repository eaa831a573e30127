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
        bunker.segregation.turbine=true`. Figures 12.2 and 12.5 are figures whose data are lost; their stated
        ranges are compared (the classes of 16 mm and finer from about 80 % to 10 % of the discharge without the
        turbine, almost constant till 100 t are left with it). With the stream fed mixed (the default) they are
        not reproduced: the default model (2 x 4000 spheres, 0.35 m, 7 coarse spheres wide) discharges 70, 68,
        67, 64, 62, 61, 56, 60, 64, 70 % by tenth; a slice as wide as the thesis's bunker in coarse spheres
        (15 000 spheres, `slice: 3`, 0.86 m, about an hour) shows the direction, 58, 65, 71, 73, 75, 59, 62, 65,
        58, 55 % (a second seed 55, 63, 65, 73, 73, 64, 66, 63, 59, 60 %), not the range, and through the turbine
        67, 65, 69, 67, 69, 74, 64, 63, 53, 52 %, not flattened. Fed by a stratified belt (`belt_layer:
        stratified`: the coarse on top of the belt's layer, thrown farther off the head pulley, the first cause
        of section 12.1; two seeds, 52-68 min on one thread each, side by side), the same slice discharges 60,
        74, 78, 81, 74, 66, 59, 59, 48, 43 % without the turbine (seed 2: 60, 70, 80, 80, 75, 62, 60, 58, 49, 49
        %; the direction of Figure 12.2, from 80 % to 43-49 %, not to 10 %; the coarse rim on the conveying
        side, left last) and 69, 63, 67, 62, 71, 73, 69, 63, 58, 48 % through it (seed 2: 64, 69, 69, 66, 70,
        68, 69, 65, 53, 50 %; within 11 and 6 points over the first seven tenths against 22 and 20 without;
        coarser over the last 20-30 %): Figure 12.5 in kind. The layer's depth and the pulley's radius are plausible
        values, not the thesis's; the drift comes from the pulley's throw (a layer sorted but thrown at the belt's
        speed, `layer_depth: 0 m`, drifts 74 -> 54-57 %, as the mixed stream), and doubling the layer (0.24 m) gives
        82 -> 40 % against 81 -> 43 %: no plausible belt closes the gap to 10 %, which lies in the model's depth (a
        quarter of its width against the thesis's 1.7); a square model fed so (20 000 spheres, 0.57 m) drifts less,
        73 -> 58 %, then 66 %.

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
