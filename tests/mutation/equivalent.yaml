# Reviewed equivalent mutants (issue 16 item 3): a mutant that survives every test and that no input
# the node can receive distinguishes. Each entry names the file, the line before and after the
# mutation (as tests/mutation/run.py prints them) and why no test can tell the two apart. An entry
# that matches no mutant of the source is an error (stale), so the list follows the code.
#
# Two kinds only:
#  - truly equivalent: the changed value or branch cannot change any result (a capacity above the
#    proven bound, a branch whose body has no effect for the excluded value);
#  - a boundary between > and >= (or < and <=) on a real computed from measurements or a fit: the
#    two differ only when the computed value equals the threshold exactly, a single point no
#    measured input reaches.
#    Boundaries of parameters (validate) and of integer counters are never listed here: those have
#    tests at the bound (tests/test_controller_rejects.cpp, test_supervisor_rejects.cpp).
equivalent:
  - file: controller/src/fuzzy.cpp
    original: "constexpr int kMaxPoints = 2 + kMaxTerms * 5 + (kMaxTerms * (kMaxTerms - 1) / 2) * 9;"
    mutated: "constexpr int kMaxPoints = 2 + kMaxTerms * 5 + (kMaxTerms * (kMaxTerms - 1) / 2) * 10;"
    reason: >-
      A buffer capacity above the proven maximum number of breakpoints (9 per pair of terms is the
      bound; more room is never used): no result changes.
  - file: controller/src/fuzzy.cpp
    original: "if (b <= R(0.0)) continue;"
    mutated: "if (b < R(0.0)) continue;"
    reason: >-
      Memberships are never negative, and for b == 0 the skipped body computes w = min(a, 0) = 0,
      which cannot raise an activation slot that starts at 0: the skip is an optimisation only.
  - file: supervisor/src/monitors.cpp
    original: "const bool flowing = controller::nodeHypot(ia, controller::clarke(ia, ib).beta) > p.phase_expected_min_A;"
    mutated: "const bool flowing = controller::nodeHypot(ia, controller::clarke(ia, ib).beta) >= p.phase_expected_min_A;"
    reason: >-
      Real boundary: the magnitude of the measured current vector equal to the 2 A level exactly.
  - file: supervisor/src/contact_calibration.cpp
    original: "if (u0 * travel_per_rad_mm > R(0.05) || -u0 * travel_per_rad_mm > R(1.0)) return false;"
    mutated: "if (u0 * travel_per_rad_mm > R(0.05) || -u0 * travel_per_rad_mm >= R(1.0)) return false;"
    reason: >-
      Real boundary: the fitted contact root exactly 1 mm before the first sample (a least-squares
      root of noisy data).
  - file: supervisor/src/contact_calibration.cpp
    original: "if (s.retract_target_set && s.setpoint_rad <= s.retract_target_rad) {"
    mutated: "if (s.retract_target_set && s.setpoint_rad < s.retract_target_rad) {"
    reason: >-
      Real boundary: the ramped setpoint equal to the retract target exactly; the mutant takes the
      same branch (setpoint clamped to the target, phase TARE) on the next tick.
  - file: supervisor/src/supervisor_core.c
    original: "if (p->calibration_timeout_cycles > cap) cap = p->calibration_timeout_cycles;"
    mutated: "if (p->calibration_timeout_cycles >= cap) cap = p->calibration_timeout_cycles;"
    reason: >-
      The maximum of the timeouts: when they are equal, assigning the equal value leaves cap as it
      was.
  - file: supervisor/src/supervisor_core.c
    original: "if (p->gap_timeout_cycles > cap) cap = p->gap_timeout_cycles;"
    mutated: "if (p->gap_timeout_cycles >= cap) cap = p->gap_timeout_cycles;"
    reason: >-
      The maximum of the timeouts: when they are equal, assigning the equal value leaves cap as it
      was.
  - file: supervisor/src/supervisor_core.c
    original: "if (p->recovery_timeout_cycles > cap) cap = p->recovery_timeout_cycles;"
    mutated: "if (p->recovery_timeout_cycles >= cap) cap = p->recovery_timeout_cycles;"
    reason: >-
      The maximum of the timeouts: when they are equal, assigning the equal value leaves cap as it
      was.
  - file: supervisor/src/supervisor_core.c
    original: "c->ok = cmd_ok ? 1 : 0;"
    mutated: "c->ok = cmd_ok ? 2 : 0;"
    reason: >-
      The command's ok flag is read in one place only, as c.ok != 0U (whether a valid command
      updates calibrate_seen): 2 and 1 are both "valid", so no result changes.
  - file: supervisor/src/supervisor_core.c
    original: "uint16_t mask = (uint16_t)((1U << EMB_MON_COUNT) - 1U);"
    mutated: "uint16_t mask = (uint16_t)((2U << EMB_MON_COUNT) - 1U);"
    reason: >-
      The mutant also enables bit EMB_MON_COUNT, which is no monitor: the enabled mask is only read
      bit by bit for the monitors 0 .. EMB_MON_COUNT - 1, so the extra bit reaches no counter, latch
      or output.
  - file: controller/src/fuzzy_pid.cpp
    original: "{4, 4, 4, 0, 0, 0, 0},"
    mutated: "{4, 4, 4, 0, 0, 1, 0},"
    reason: >-
      Padding of the 3 x 3 stretch-factor table in the 7 x 7 RuleTable: inference reads only the
      first 3 entries of each row (the inputs have 3 terms), so the padding is never read.
  - file: controller/src/fuzzy.cpp
    original: "if (x >= l1.lo && x <= l1.hi && x >= l2.lo && x <= l2.hi) add(x);"
    mutated: "if (x >= l1.lo && x < l1.hi && x >= l2.lo && x <= l2.hi) add(x);"
    reason: >-
      A crossing exactly at l1.hi is at a vertex of l1's term (its b or c), which add(t.b) / add(t.c)
      put among the breakpoints already: the mutant drops a duplicate point, a zero-width piece of the
      centroid's integration, so no output changes. (Found surviving by issue 15's mutation sample.)
  - file: supervisor/src/supervisor_core.c
    original: "c->effective = (mode == EMB_CMD_APPLY || mode == EMB_CMD_RELEASE) ? mode : s->held_mode;"
    mutated: "c->effective = (mode == EMB_CMD_APPLY && mode == EMB_CMD_RELEASE) ? mode : s->held_mode;"
    reason: >-
      Truly equivalent: the two lines above have just set s->held_mode to mode whenever mode is APPLY
      or RELEASE, so both branches give s->held_mode (the mutant always takes the second). The
      expression states the intent ("a valid APPLY or RELEASE, else the held one"); simplifying it to
      s->held_mode would remove the mutant, left for a session that re-runs the model checker and WP.
  - file: controller/src/fuzzy_pid.cpp
    original: "static constexpr RuleTable kRules = {{{0, 1, 2, 0, 0, 0, 0},"
    mutated: "static constexpr RuleTable kRules = {{{0, 1, 2, 1, 0, 0, 0},"
    reason: >-
      Truly equivalent: column 3 of the stretch table is never read; the stretch calculator's |EC|
      input has three terms (S, M, B), so inference visits columns 0-2 only (the 3 x 3 entries are
      pinned by "VUF: the stretch rule table is the documented one, entry by entry").
  - file: controller/src/fuzzy.cpp
    original: "if (!l1.valid || !l2.valid || l1.s == l2.s) continue;"
    mutated: "if (!l1.valid || !l2.valid && l1.s == l2.s) continue;"
    reason: >-
      Truly equivalent: the lines the mutant no longer skips either are parallel (the division gives
      a non-finite x, which add() refuses) or pair a valid line with an unused zero line (its span is
      [0, 0], so at most the point 0 is added); an extra breakpoint on a linear piece leaves the
      piecewise-linear integral exact.
