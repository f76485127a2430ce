# Counter-evidence (defeaters) of the safety case (issue 16 item 5): the doubts an assessor would
# raise against the confidence branch of the GSN (evidence/confidence.py), each attached to the element
# it challenges, with either its resolution (what answers it) or the residual risk that stays and why
# it is accepted. ci/evidence fails on a defeater without exactly one of the two, or one that
# challenges an element the argument no longer has. Review this list when a measure changes.
defeaters:
  - id: D1
    challenges: G_conf_rte
    doubt: >-
      Frama-C EVA shows the decision core free of run-time errors for every input, parameter and
      state, but proves none of its functional invariants (a latched fault stays latched until a
      reset after the quiet time, the applied reaction is the most severe latched one, the state
      stays in range) for the real thresholds.
    resolution: >-
      Frama-C WP proves them as ACSL contracts of emb_sup_core_step for every parameter validate()
      accepts (G_conf_invariants, Sn_wp; spec/prove/README.md): counters saturate and never wrap,
      latch until a valid reset after the quiet time, the most severe reaction, state, demand and
      target in range, the state invariant kept from step to step. The proof's own assumptions are D7.
  - id: D2
    challenges: Sn_mutation
    doubt: >-
      The mutation score of a CI run comes from a seeded sample (ci/mutation defaults), not from every
      mutant of controller/ and supervisor/.
    residual_risk: >-
      A sample's score has a binomial uncertainty (with 12 mutants per group, a true score of 80 %
      passes a 90 % gate in about 27 % of samples). The sample is seeded and reproducible; the larger
      sample measured for this commit and its reviewed survivors are in tests/mutation/README.md, and
      `ci/mutation --all` runs every mutant (hours) before a release.
  - id: D3
    challenges: G_conf_mutation
    doubt: >-
      A surviving mutant judged equivalent by review could hide a missing test.
    residual_risk: >-
      Every equivalent mutant is listed in tests/mutation/equivalent.yaml with the reason no test can
      tell it apart; an entry that matches no mutant fails the run (stale), so the list follows the
      code. The review is the residual: a second reviewer signs the file's changes.
  - id: D4
    challenges: Sn_mcdc
    doubt: >-
      MC/DC is measured on the host build (x86-64, clang 19, -O2), not on the object code that runs on
      the brake's microcontroller.
    resolution: >-
      The target runs the same source: ci/pil runs the node on a Cortex-M4F in QEMU and compares it with
      the host's float32 build bit for bit on 18 cases (same decisions on the same tick), and ci/float32
      compares the float32 host with the double host on every built-in scenario (TGT-001, TGT-002).
  - id: D5
    challenges: Sn_coverage
    doubt: >-
      Line and branch coverage show which code the tests ran, not that the tests checked what it did.
    resolution: >-
      The mutation score (G_conf_mutation) shows the tests fail when the code they run is changed; MC/DC
      (G_conf_mcdc) shows each condition's own effect on its decision was exercised.
  - id: D6
    challenges: Sn_witness
    doubt: >-
      A witness shows a premise reachable in the model (the real C core with abstracted timing and
      inputs), not that the monitored situation occurs on the brake.
    resolution: >-
      The bench's fault scenarios drive every monitor to its fault on the actuator model and check the
      detection time and reaction (testbench fault checks, SUP requirements of spec/requirements.yaml).
  - id: D7
    challenges: Sn_wp
    doubt: >-
      The WP proof rests on a model: floats as real numbers (no rounding, no NaN), each pointer
      parameter of the step in its own memory region, and the step's preconditions, which its C++
      callers are not proved to meet: parameters as validate() accepts them, and the state invariant,
      which emb_sup_core_init establishes (its memset is outside WP's memory model).
    residual_risk: >-
      The contracts on floats are comparisons and copies (the target's clamp), where rounding cannot
      matter; the NaN paths are checked by EVA with IEEE semantics (a non-finite target is rejected
      before the clamp, 0 alarms). The separation is a precondition of the step that every caller meets
      with four distinct objects (supervisor.cpp, the SPIN model, the node). validate() rejects every
      parameter outside params_ok (tests/test_supervisor_rejects.cpp, at the bounds). The initial state is all
      zero, which the invariant admits, and the unit tests pin emb_sup_core_init's result. Accepted by
      the supervisor's owner.
