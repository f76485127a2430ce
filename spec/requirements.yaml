# Requirements of the EMB node's supervisor. Each entry: id, text, rationale, goals, verified_by.
# goals: the safety goals (SG1-SG4 of spec/safety_concept.md section 2) the requirement serves;
#   the evidence bundle's GSN argument (ci/evidence) hangs each requirement under them.
# verified_by keys:
#   modelcheck: property names in spec/supervisor.pml (run by ci/modelcheck)
#   tests:      Catch2 tags carried by unit / closed-loop tests in tests/ (e.g. "[SUP-004]")
#   properties: RapidCheck property names in property_tests/ (the property-test issue adds them)
#   review:     document and section, for a requirement verified by analysis rather than by test
#   integration: check names of ci/can-vm-test (CHECKS in can/vm/vm_checks.py), on a real kernel
#   fuzz:       libFuzzer targets in fuzz/ (fuzz_<name>.cpp), run by ci/fuzz
#   pil:        ci/pil scenarios (SCENARIOS in target/pil/run.py) or "hostile": the node on the
#               Cortex-M4F in QEMU against the host's plant
#   float32:    "every_scenario": ci/float32, the float32 build against the double build on every
#               built-in scenario, family and loop structure (tests/float32/compare.py)
# Goals and hazards: spec/safety_concept.md. tools: spec/check_requirements.py checks that every
# named verification exists.
requirements:
  - id: SUP-001
    text: >-
      The supervisor has the states INIT, CALIBRATING, RELEASED, GAP_ELIMINATION, FORCE_TRACKING,
      GAP_RECOVERY and FAULT, and its decisions are one pure step function over plain-data state with
      an extern "C" entry (emb_sup_core_step), without heap, globals or unbounded loops.
    rationale: The same code runs on the ECU, in the bench and under the model checker.
    goals: [SG1, SG2, SG3, SG4]
    verified_by:
      tests: ["[SUP-001]"]
      review: ["supervisor/include/emb/supervisor/supervisor_core.h (C API, plain structs)"]
  - id: SUP-002
    text: >-
      Calibration learns the contact angle within 0.015 mm of the true contact and the curve g(theta)
      within 3 % between 1 and 16 kN, from clearances of 0 to 2 mm; calibrate is taken on its rising edge.
    rationale: The learned contact sets the 1 +/- 0.02 mm release clearance and the force/position switch (section 3.3).
    goals: [SG2, SG4]
    verified_by:
      tests: ["[SUP-002]"]
  - id: SUP-003
    text: >-
      A calibration that finds no contact within 6 mm, an implausible contact stiffness, no force
      signal, or that exceeds its timeout latches CALIBRATION with the bridge off.
    rationale: Without a trusted contact angle no position target is meaningful.
    goals: [SG1, SG2]
    verified_by:
      tests: ["[SUP-003]"]
  - id: SUP-004
    text: After a release the pad clearance returns to 1 +/- 0.02 mm and the supervisor reports RELEASED.
    rationale: Section 5.2.1 of the paper; too small a clearance drags, too large a one delays braking.
    goals: [SG2]
    verified_by:
      tests: ["[SUP-004]"]
      properties: ["clearance after release"]
  - id: SUP-005
    text: A phase current above the over-current trip for 1 ms latches OVER_CURRENT and switches the bridge off.
    rationale: safety_concept.md table 3, SG3.
    goals: [SG3]
    verified_by:
      tests: ["[SUP-005]"]
  - id: SUP-006
    text: >-
      An open motor phase is detected (PHASE_CURRENT) within 11 ms while braking on the calibrated set,
      and the bridge is switched off; invalid or non-finite current readings raise the same fault.
    rationale: safety_concept.md table 3, SG1.
    goals: [SG1]
    verified_by:
      tests: ["[SUP-006]"]
  - id: SUP-007
    text: >-
      An invalid encoder or an impossible encoder jump latches ENCODER within 0.3 ms with the bridge
      off; a reset after it recalibrates.
    rationale: Without the angle the motor cannot be commutated and the contact reference is lost.
    goals: [SG1, SG2]
    verified_by:
      tests: ["[SUP-007]"]
  - id: SUP-008
    text: A DC link outside 36-60 V or invalid for 5 ms latches SUPPLY with the bridge off.
    rationale: safety_concept.md table 3.
    goals: [SG1, SG3]
    verified_by:
      tests: ["[SUP-008]"]
  - id: SUP-009
    text: >-
      Force-sensor dropout (5 ms), reading out of range or not finite (3 ms), stuck (10 ms once the
      position moved the force by 300 N) and implausible against g(theta) (10 ms) latch their faults;
      braking continues by position on g^-1(target).
    rationale: safety_concept.md section 5, reaction FORCE_BY_POSITION; SG1.
    goals: [SG1, SG3]
    verified_by:
      tests: ["[SUP-009]"]
  - id: SUP-010
    text: The force loop is only ever demanded while the pads are in contact (force reading and learned angle agree).
    rationale: Force control in the gap would drive the screw at full speed into the disc (paper section 3.3).
    goals: [SG3, SG4]
    verified_by:
      modelcheck: [no_force_without_contact]
      tests: ["[SUP-010]"]
  - id: SUP-011
    text: FAULT is latched and left only by a valid reset command after 100 ms without any monitor condition.
    rationale: A fault must not clear itself while its cause may still be there.
    goals: [SG1, SG2, SG3]
    verified_by:
      modelcheck: [fault_left_only_by_reset]
      tests: ["[SUP-011]"]
  - id: SUP-012
    text: A monitor condition present for its debounce time has brought the supervisor to FAULT by the end of that cycle.
    rationale: The detection times of safety_concept.md table 3 are the debounce times.
    goals: [SG1, SG3]
    verified_by:
      modelcheck: [fault_within_debounce]
      tests: ["[SUP-012]"]
  - id: SUP-013
    text: RELEASED is never entered directly from GAP_ELIMINATION or FORCE_TRACKING, only through GAP_RECOVERY.
    rationale: RELEASED tells the master the clearance is restored.
    goals: [SG2]
    verified_by:
      modelcheck: [released_only_via_recovery]
  - id: SUP-014
    text: >-
      A release without faults reaches RELEASED through GAP_RECOVERY, given that the brake reaches the
      release position within the recovery timeout.
    rationale: Liveness of the release (no state in which the brake hangs).
    goals: [SG2]
    verified_by:
      modelcheck: [release_reaches_released]
      tests: ["[SUP-014]"]
  - id: SUP-015
    text: An apply without faults reaches FORCE_TRACKING, given that the pads touch within the gap timeout.
    rationale: Liveness of the apply (SG4).
    goals: [SG4]
    verified_by:
      modelcheck: [apply_reaches_force_tracking]
      tests: ["[SUP-015]"]
  - id: SUP-016
    text: >-
      The force target handed to the cascade is within [0, 28.5 kN] (95 % of the force sensor's 30 kN
      range) whatever the command; no accepted command, at or beyond that limit, on any plant within
      the spec, with any force-law family and loop structure, clamps above SG3's 30 kN. A force reading
      at 99 % of full scale or above (possibly clipped) is a FORCE_RANGE condition, and braking by
      position is capped at the force the curve g(theta) was learned to.
    rationale: >-
      SG3. A target at full scale cannot be tracked: the reading clips at 30 kN and the loop winds the
      force to 34.5 kN (issue 12); safety_concept.md section 2 gives the margin.
    goals: [SG3]
    verified_by:
      modelcheck: [target_bounded]
      tests: ["[SUP-016]"]
      properties: ["no accepted command over-clamps"]
  - id: SUP-017
    text: A latched fault whose reaction is BRIDGE_OFF switches the bridge off whatever else is latched.
    rationale: The most severe reaction wins (safety_concept.md section 5).
    goals: [SG3]
    verified_by:
      modelcheck: [severe_fault_bridge_off]
      tests: ["[SUP-017]"]
  - id: SUP-018
    text: Every supervisor state is reachable.
    rationale: An unreachable state is dead code in the safety logic, or a missing transition.
    goals: [SG1, SG4]
    verified_by:
      modelcheck: [all_states_reachable]
  - id: SUP-019
    text: The supervisor never produces an undefined state and never blocks; a corrupted state byte latches a fault.
    rationale: Defined behaviour for every input and state.
    goals: [SG1, SG2, SG3]
    verified_by:
      modelcheck: [valid_end_states]
      tests: ["[SUP-019]"]
  - id: SUP-020
    text: >-
      A command that is invalid (missing, stale, failed E2E, not finite, unknown mode) is bridged by the
      last valid command; after 20 ms COMMAND latches and the last valid command is kept (HOLD_COMMAND).
    rationale: safety_concept.md section 5, HOLD_COMMAND - neither release a braking wheel nor apply a released one.
    goals: [SG1, SG2]
    verified_by:
      tests: ["[SUP-020]"]
  - id: SUP-021
    text: No contact at the approach target for 20 ms, or within the gap timeout, latches GAP_STALL.
    rationale: SG4; worn or missing pads.
    goals: [SG4]
    verified_by:
      tests: ["[SUP-021]"]
  - id: SUP-022
    text: Gap recovery that does not reach the release position within its timeout latches RECOVERY.
    rationale: A jammed screw must be reported.
    goals: [SG2]
    verified_by:
      tests: ["[SUP-022]"]
  - id: SUP-023
    text: No fault is reported on any healthy built-in scenario, on either parameter set (no false alarms).
    rationale: A false alarm on a service brake is a loss of braking.
    goals: [SG1]
    verified_by:
      tests: ["[SUP-023]"]
      properties: ["false-alarm freedom"]
  - id: SUP-024
    text: NaN or infinite targets, unknown command modes and out-of-range inputs give a defined reaction, never NaN out.
    rationale: Standards of this project (bad input gets a defined safe reaction).
    goals: [SG2, SG3]
    verified_by:
      tests: ["[SUP-024]"]
  - id: SUP-025
    text: A parameter file with an invalid supervisor parameter is refused at load with a message naming the field.
    rationale: The node must never start on thresholds nobody meant.
    goals: [SG1, SG3]
    verified_by:
      tests: ["[SUP-025]"]
  - id: SUP-026
    text: The thresholds, debounce times and reactions are those of spec/safety_concept.md table 3.
    rationale: One source of truth for the assessor.
    goals: [SG1, SG2, SG3, SG4]
    verified_by:
      review: ["spec/safety_concept.md section 3 against supervisor/src/supervisor_core.c emb_sup_default_params and supervisor/include/emb/supervisor/monitors.hpp"]
  - id: SUP-027
    text: >-
      Force control starts only with the pads on the disc, and an approach from the gap switches
      within 400 encoder counts (0.35 mm) of the true contact angle, for any plant within the spec.
    rationale: Section 3.3's force/position switch; the bound is the 150 N threshold on the softest pads plus the sample age.
    goals: [SG3, SG4]
    verified_by:
      properties: ["contact-point switch"]
      tests: ["[SUP-027]"]
  - id: SUP-028
    text: >-
      Every injected fault with an unconditional detection time (dropout, offset beyond the band,
      encoder loss, supply out of window, command loss) is detected within its stated time on any plant
      within the spec, and the stated reaction follows.
    rationale: safety_concept.md table 3 must hold beyond the bench's fixed scenarios.
    goals: [SG1, SG3]
    verified_by:
      properties: ["fault reaction"]
      tests: ["[SUP-028]"]
  - id: SUP-029
    text: The decision core agrees cycle by cycle with a reference model of the transition rules of safety_concept.md section 4.
    rationale: A second, independent statement of the rules, exercised on random sequences.
    goals: [SG1, SG2, SG3, SG4]
    verified_by:
      properties: ["supervisor state machine against its reference model"]
      tests: ["[SUP-029]"]
  - id: SUP-030
    text: >-
      Force while released (SG2): in RELEASED, a force reading above the contact threshold (150 N) or
      the screw within 0.3 mm of the learned contact, and in FAULT while a release is held, a force
      reading above the threshold with the screw back at the release angle, latches FORCE_RELEASED
      after 20 ms; the node then retracts 1 mm beyond the release position (EMB_DEMAND_RETRACT),
      whatever apply is held, unless a BRIDGE_OFF fault switches the bridge off. On the calibrated
      sets a 1.3 mm pad swell at the release position is off the disc within SG2's 100 ms.
    rationale: >-
      SG2 (safety_concept.md): unintended application must be removed within 100 ms. Switching the
      bridge off instead left the pads dragging at 420 N (the screw barely back-drives at that force).
    goals: [SG2]
    verified_by:
      modelcheck: [released_force_faults, released_force_retracts]
      tests: ["[SUP-030]"]
  - id: SUP-031
    text: >-
      Thermal protection (issue 15): from a trusted winding-temperature reading the node limits the
      phase current linearly from the cascade's limit at 125 C to the motor's continuous rating at
      145 C; a reading above 155 C (class F) for 100 ms latches OVER_TEMPERATURE, whose reaction is
      BRIDGE_OFF whatever else is latched or held; a reading that is invalid, not finite or outside
      [-40, 200] C (open or shorted NTC) limits the current to the continuous rating without a trip.
      A 60 s hold at 25 kN on the calibrated set derates before its winding reaches 155 C; holds at
      10 kN and 20 kN do not derate within 60 s.
    rationale: >-
      Holding 25 kN needs ~18.5 A, about 2.3 times the 8 A continuous rating of a 400 W-class motor:
      without a limit the winding passes its insulation limit within a minute. Derating trades
      clamping force for the winding (the hazard is in safety_concept.md, "Thermal protection"); the
      trip is the last line when derating cannot hold it (cooling lost).
    goals: [SG1]
    verified_by:
      modelcheck: [over_temperature_bridge_off]
      tests: ["[SUP-031]"]
  - id: SUP-032
    text: >-
      DC link (issue 15): on the calibrated sets (1 mF, a 0.1 ohm source that cannot sink current) the
      brake chopper (on at 58 V, off at 57 V, 4 ohm) keeps the bus inside the SUPPLY window on every
      healthy built-in scenario and on any generated plant, supply (40-56 V), law and profile up to a
      full-scale release. With the chopper failed, a measured bus above 60 V for 5 ms latches SUPPLY,
      the bridge applies the zero vector and the bus rises no further; it stays below the
      capacitors' 100 V rating. The SUPPLY detection time counts from the measured bus leaving the
      window.
    rationale: >-
      Releasing 20 kN returns ~10 J from the pads; a diode-fed 48 V converter cannot take it back and
      1 mF would rise to ~150 V. The chopper is the reaction; SUPPLY is the safety mechanism for its
      failure (safety_concept.md, "DC link and regeneration"; plant/PARAMETERS.md, "DC link").
    goals: [SG1, SG3]
    verified_by:
      properties: ["DC link within its window", "failed chopper"]
      tests: ["[SUP-032]"]
  - id: SUP-033
    text: >-
      Online contact re-learning (issue 19 item 5): on every apply the node fits the contact point from
      the tared force readings between 60 and 600 N (the calibration's quadratic, each reading placed
      at the encoder angle force_delay_s before it arrived) and moves the learned curve g(theta) by
      0.2 of a fitted difference up to 0.06 mm, by all of a larger one, at most 0.1 mm per apply; a
      fit that is not a clean loading pass (no free-pad reading before it, too few samples, slope or
      root implausible, more than 0.6 mm off) changes nothing. On the calibrated set a calibration
      stale by 0.3 mm of wear (learned at 1.0 mm, pads at 1.3 mm) releases to 1 +/- 0.02 mm from the
      3rd release on for every family, loop structure and seeds 1-3; under 0.3 mm of wear spread over
      300 applies at least 95 % of the releases end within 1 +/- 0.02 mm and none beyond 0.03 mm. Below
      jump_mm the gain is a running mean's, 1 / (1 + fits since the last whole step), down to 0.2. Pads
      closer than learned by up to the contact margin do not make the contact state chatter (every
      family and loop reaches its force). On every generated plant of the node's spec, pads moved by up
      to +/-0.25 mm since calibration, 8 applies of 5-25 kN: no apply stalls, no fault latches, and from
      the 6th release on every release ends within 1 +/- 0.05 mm (the band itself from the 3rd release
      on about 97 % of them: supervisor/CONTACT_TRACKING.md).
    rationale: >-
      Every position target derives from the learned contact; pad wear moves it forward between
      calibrations and the release clearance of section 5.2.1 (1 +/- 0.02 mm) is lost without a
      calibrate command. supervisor/CONTACT_TRACKING.md gives the measured scatter and bias of the
      per-apply fit and why the gains are what they are. Too little clearance drags the pads without a
      command (SG2), too much lengthens every apply (SG1).
    goals: [SG1, SG2]
    verified_by:
      tests: ["[SUP-033]"]
      properties: ["a stale calibration is re-learned within a stated number of applies"]
  - id: SUP-034
    text: >-
      Braking on the force estimate (issue 19 item 4): a force sensor found dead (FORCE_RANGE,
      FORCE_DROPOUT, FORCE_STUCK) asks for FORCE_BY_ESTIMATE, the force loop closed on the node's
      estimator (estimator/, which does not read the force sensor), while nothing more severe is
      latched; the core demands it only in a cycle whose estimate is healthy and only while every
      cycle of this FAULT had a healthy estimate, and brakes by position (g^-1(target)) from the first
      cycle without one until a reset. A sensor found dead is not also judged FORCE_IMPLAUSIBLE. On the
      calibrated set, a force-sensor dropout during a 20 kN hold on pads 20 % softer than the restored
      calibration ends within 5 % of 20 kN on the estimate for every family and loop structure (by
      position: 12.7 kN).
    rationale: >-
      By position is exact only while the pads are as calibrated: pad wear, temperature and a stiffness
      drift go straight into the force (SG1 under-braking, SG3 over-clamping). The estimator tracks the
      pads' stiffness and contact from the motor's torque balance, but its health can drop; a force that
      jumps between the estimate and g^-1 each time it flickers is worse than either, hence the latch.
    goals: [SG1, SG3]
    verified_by:
      modelcheck: [estimate_only_when_healthy, sensor_dead_brakes_on_estimate]
      tests: ["[SUP-034]"]
  - id: CTL-001
    text: A step from rest to any target in [1, 28.5] kN on any plant within the spec peaks below target + 2 % + 100 N.
    rationale: Over-clamping (SG3); the paper reports 0.3-0.4 % overshoot on its nominal plant.
    goals: [SG3]
    verified_by:
      properties: ["bounded overshoot"]
      tests: ["[CTL-001]"]
  - id: CTL-002
    text: The q-current reference never exceeds the current limit and no cascade or supervisor output is NaN or Inf, with or without faults.
    rationale: Every limit explicit; bad values never reach the bridge.
    goals: [SG3]
    verified_by:
      properties: ["limits"]
      tests: ["[CTL-002]"]
  - id: CTL-003
    text: >-
      Every controller parameter outside its documented range (cascade, PID gains, fuzzy laws) is
      refused with a message naming the field, and every non-finite or out-of-domain input to a
      controller block (PID, speed observer, fuzzy inference, force laws, cascade sensors) is flagged
      and gives its defined output: the last output, zero, or the bridge off.
    rationale: Bad parameter files and bad sensor values must never reach the bridge as NaN or as an unchecked gain.
    goals: [SG3]
    verified_by:
      tests: ["[CTL-003]"]
      fuzz: ["fuzzy_engine", "param_loader"]
  - id: CTL-004
    text: >-
      For every force-law family in both loop structures, on any plant within the spec, a step between
      any two holds in 0.5-28.5 kN keeps the pads on the disc (no lift-off, no FORCE_TRACKING ->
      GAP_ELIMINATION), overshoots the new target by at most max(1 % of the step, 50 N) + 30 N, and is
      within max(1 % of the target, 50 N) of it from 0.35 s after the step on; a step of 0.2-2 kN is
      within 50 N of its target from 80 ms after the step on and overshoots it by at most
      max(1 % of the step, 50 N).
    rationale: >-
      The force loop must work over the whole envelope, not only the paper's large steps (issue 14):
      the first wave's single loop let the pads lift off and cycle at 500 N, and its multi-loop
      overshot 5 % on 2 kN steps at 20 kN.
    goals: [SG3]
    verified_by:
      properties: ["every hold settles, any family and loop structure",
                   "small steps settle within 80 ms at every force, any family and loop structure"]
      tests: ["[CTL-004]"]
  - id: CTL-005
    text: >-
      With field weakening enabled (cascade.field_weakening), the d-current reference is never positive
      nor beyond min(max_d_current_A, psi / L, 0.95 current limit) in magnitude, and the reference
      current vector stays within the current limit; on calibrated_fw every force-law family in the
      multi-loop structure settles 15 kN from rest within 0.130 s, 25 kN within 0.198 s and exp_step20k
      (35 ms dead zone) within 0.208 s, overshooting by at most 0.5 % without a fault, and keeps
      CTL-004 on the envelope suite. Without it the d reference is 0 (the paper's current control).
      The field-weakening bound of emb-bench bound takes the most-torque current vector within the
      current circle and the steady-state voltage circle (checked against a grid search) and is at
      least as fast as every held d current.
    rationale: >-
      Issue 15: with i_d = 0 every controller settles 7-18 % above the i_d = 0 bound, above the paper's
      own figures; the calibrated motor's flux current (7.3 A) is well inside its 25 A limit, so field
      weakening can reach them within the same current and voltage limits.
    goals: [SG3]
    verified_by:
      properties: ["limits", "every hold settles, any family and loop structure"]
      tests: ["[CTL-005]"]
  - id: CAN-001
    text: >-
      The frame codec and spec/emb.dbc agree on every message (id per node, length, cycle time,
      sender) and every signal (start bit, length, byte order, sign, scale, offset, range, unit,
      multiplexing); no two signals of one page overlap.
    rationale: The master's DBC-generated code and the node must read the same bits.
    goals: [SG1, SG2]
    verified_by:
      tests: ["[CAN-001]"]
  - id: CAN-002
    text: >-
      Every BrakeCommand, BrakeStatus and BrakeDiag frame is protected by E2E Profile 1 (CRC-8/SAE-J1850
      over Data ID = CAN id in mode BOTH and the payload; 4-bit alive counter 0..14), matching the
      published check values.
    rationale: Corruption, repetition, loss, delay and masquerade of another wheel's frame must be detected (SG1, SG2).
    goals: [SG1, SG2]
    verified_by:
      tests: ["[CAN-002]"]
  - id: CAN-003
    text: >-
      The receiver runs the E2E state machine once per 10 ms receive cycle (window 3, VALID after 2 OK
      cycles from INIT, INVALID after a window without an OK cycle, VALID again on one OK frame,
      evaluated at that frame), so that a missing frame counts.
    rationale: A frame that never comes must count as much as a bad one.
    goals: [SG1, SG2]
    verified_by:
      tests: ["[CAN-003]"]
  - id: CAN-004
    text: >-
      A command frame with a bad CRC, a repeated or jumped counter, a wrong length, an unknown mode,
      a target outside 0..28500 N, or a reserved bit set is rejected, counted by reason in BrakeDiag,
      and changes neither the target nor the mode; a CRC-correct frame with bad content does not move
      the counter; accepted frames decode and re-encode to the same bytes.
    rationale: SG2 and SG3; no malformed frame may command the brake.
    goals: [SG2, SG3]
    verified_by:
      tests: ["[CAN-004]"]
      fuzz: ["can_frame"]
      integration: ["reject_bad_crc", "reject_repeated_counter", "reject_jumped_counter", "reject_wrong_dlc",
                    "reject_unknown_mode", "reject_out_of_range"]
  - id: CAN-005
    text: >-
      The command is invalid when its last accepted frame is older than 30 ms or the E2E state is not
      VALID; the supervisor then holds the last valid command and latches COMMAND 20 ms later
      (SUP-020), i.e. within 52 ms of the last good frame, visible in BrakeStatus within one more status
      period; a master whose good frames are at most 48 ms apart never latches COMMAND, in any phase.
    rationale: SG1 (FTTI 200 ms); a lost master must be detected well inside it.
    goals: [SG1]
    verified_by:
      tests: ["[CAN-005]"]
      properties: ["command bridging window"]
      integration: ["command_loss_deadline", "calibrate", "apply_20kN", "release_clearance"]
  - id: CAN-006
    text: >-
      emb-node given a bad argument, a missing interface or a non-CAN interface prints one line naming
      the problem and exits 2; without kernel CAN support it says so and exits 2.
    rationale: Standards of this project (bad input gets a clear error and a non-zero exit).
    goals: [SG1]
    verified_by:
      tests: ["[CAN-006]"]
      integration: ["bad_arguments"]
  - id: CAN-007
    text: >-
      On SIGINT or SIGTERM emb-node releases the brake through GAP_RECOVERY to RELEASED before it exits
      (exit 0), from every state; in FAULT it drives to the release position where the reaction can
      drive the motor (the fault stays latched, exit 0), and with the bridge off it says why it cannot
      (exit 1).
    rationale: Stopping the node must not leave the brake clamped without control, nor drop it unsupervised.
    goals: [SG2]
    verified_by:
      tests: ["[CAN-007]"]
      integration: ["sigint_release", "sigint_in_fault"]
  - id: CAN-008
    text: >-
      A flood of foreign and malformed frames at the full 500 kbit/s bus rate for 5 s does not crash the
      node, does not lock out the genuine command stream, and the 1 ms loop has no overrun and a p99
      lateness under 100 us (on ci/can-vm-test's virtual CPU).
    rationale: A babbling node elsewhere on the bus must not take this brake down.
    goals: [SG1, SG2]
    verified_by:
      tests: ["[CAN-008]"]
      integration: ["flood"]
  - id: CAN-009
    text: CAN error frames and bus-off are counted in BrakeDiag, flagged in BrakeStatus.CanError for one second, and logged.
    rationale: The master must know that the bus, not the brake, is the problem.
    goals: [SG1]
    verified_by:
      tests: ["[CAN-009]"]
  - id: CAN-010
    text: >-
      With SecOC on (emb-node --secoc-key-file; the VM test runs with it), every BrakeCommand carries
      the low 8 bits of a 32-bit freshness value (the master's time in 10 ms periods) and a 24-bit
      truncated AES-128-CMAC over CAN id, payload and the full FV; BrakeFreshnessSync (0x130 + node,
      100 ms) carries the full FV with its MAC. A frame is accepted only with the right MAC, an FV above
      the last accepted one and at most 32 ahead, and an arrival at most 100 ms later than the schedule
      its FV implies. Replayed, forged (masquerade) and held-back frames and a delayed duplicate stream
      are rejected and counted (BrakeDiag page 6) without moving the E2E counter or the FV, so they
      cannot lock out the genuine stream. emb-node refuses to start without either a key or --no-secoc.
    rationale: >-
      CAN-002's rationale asks that repetition and masquerade be detected; E2E Profile 1's 4-bit counter
      cannot (a stream 13-14 periods late and a recorded frame on the next counter were taken, issue 12).
    goals: [SG1, SG2, SG3]
    verified_by:
      tests: ["[CAN-010]"]
      integration: ["secoc_replay", "secoc_masquerade", "secoc_delayed_stream"]
  - id: TOOL-001
    text: >-
      emb-bench writes each output whole or not at all, through a fresh temporary in the target's
      folder, replaces only regular files (a device, FIFO, folder or symbolic link is refused, exit 2),
      checks every write including standard output (a failure is exit 1); it reads only regular input
      files of at most 4 MiB, refuses duplicate keys and numbers out of range by name, keeps every error
      to one line, and evaluates scenario references in O(log n) per tick.
    rationale: >-
      Tool confidence (ISO 26262-8 clause 11): the bench's results are evidence for every safety goal,
      so it must neither lose nor corrupt them, nor damage the machine it runs on (issue 12: as root
      `--json /dev/null` replaced /dev/null).
    goals: [SG1, SG2, SG3, SG4]
    verified_by:
      tests: ["[TOOL-001]"]
  - id: TOOL-002
    text: >-
      `emb-bench campaign --shard K/N` runs every N-th sampled plant (plants drawn as in the whole
      campaign), and `emb-bench campaign-merge` of all N shard files gives the serial campaign's
      campaign.json byte for byte except its cost (timing) block; the merge refuses a missing, repeated,
      out-of-range, foreign or malformed shard by name (exit 2). A run writes one line per finished plant
      to a partial file and `--resume` reads it back, so an interrupted shard continues where it stopped.
      `emb-bench tune --all --shard K/N` and `emb-bench tune-merge` likewise write the serial tune's
      parameter file and provenance byte for byte, and refuse a missing, repeated or foreign shard.
    rationale: >-
      Campaigns that outgrow one machine (issue 18): a shard is reproducible alone, so a failed one is
      re-run by itself, and the evidence of a sharded campaign is the same as a serial one.
    goals: [SG1, SG2, SG3]
    verified_by:
      tests: ["[TOOL-002]"]
  - id: VEH-001
    text: >-
      The vehicle model (vehicle/) conserves energy: the kinetic energy of the body and the wheels plus
      the potential energy on the grade plus the integrated disc friction work, tyre slip work, rolling
      and air resistance work stays equal to its initial value within 1 % of the losses, on every mine
      surface, empty and laden, level and 1:7 down, with rolling and with locked wheels.
    rationale: >-
      Stopping distances are read off this model (issue 20); an energy leak or a force of the wrong sign
      would move them without any other sign. The ledger integrates each loss with the RK4's own stages.
    goals: [SG1]
    verified_by:
      tests: ["[VEH-001]"]
  - id: VEH-002
    text: >-
      Four braking nodes on the vehicle (testbench/vehicle_stop.hpp): every force law stops the laden
      vehicle on the level with the energy balanced within 1 %; after one node's bridge-off or lost command
      link the brake master gives that wheel's share to the other three (a shorter stop than without
      redistribution when they have force to spare).
    rationale: >-
      ISO 3450 asks for braking after any single failure; the master's reaction to a node's FAULT status
      or silence is what keeps the stop short (issue 20 item 2).
    goals: [SG1]
    verified_by:
      tests: ["[VEH-002]"]
  - id: VEH-003
    text: >-
      Slip control in the brake master keeps every wheel's slip within the surface's peak slip +/- 0.05
      for at least 90 % of the stop (from the wheel's first entry into the band until 1 m/s) on
      roadway_muddy, locks no wheel, and stops at least 10 % shorter than locked wheels.
    rationale: >-
      On a low-mu roadway a locked wheel slides at mu(1) and steers nothing (issue 20 item 4).
    goals: [SG1]
    verified_by:
      tests: ["[VEH-003]"]
  - id: EST-001
    text: >-
      The clamping-force estimator (estimator/) run beside the node on the calibrated set estimates the
      true clamping force within 2 % RMS (600 N) and 5 % max (1500 N) of 30 kN on every built-in
      scenario while it reports itself healthy, and is healthy on at least 90 % of the ticks with a
      learned curve in every scenario that injects no fault. One exception is stated: env_fade's
      stiffness step at standstill, within 1500 N from 0.1 s after the step and never as far off as
      g(theta).
    rationale: >-
      Braking without the force sensor today uses g^-1(target), exact only while the pads are as they
      were at calibration (issue 19 items 1-2). estimator/MODEL.md gives the model, tuning and limits.
    goals: [SG1]
    verified_by:
      tests: ["[EST-001]"]
      review: ["estimator/MODEL.md (Model; Tuning; What it cannot see)"]
  - id: EST-002
    text: >-
      On pads whose stiffness is 10 % or 20 % below what the restored calibration learned, the
      estimator's error in a hold at 5, 10, 20 and 28 kN is at most 5 % of the held force from 1 s on,
      where g(theta) errs by more than half the drift at 5-20 kN.
    rationale: >-
      A stiffness drift since calibration goes straight into the by-position force (issue 19); the
      estimator's stiffness scale is what is to correct it.
    goals: [SG1]
    verified_by:
      tests: ["[EST-002]"]
  - id: EST-003
    text: >-
      The estimator's parameters are checked (validate names the first bad field); a non-finite or
      invalid angle or torque never enters its state, makes the estimate unhealthy for its step, and
      leaves the state finite; without a learned curve it reports kEstNoCurve, force 0, unhealthy.
      Its step has no heap, exceptions or data-dependent loops.
    rationale: A degraded mode may only rely on an estimate that says when it is not to be relied on.
    goals: [SG1]
    verified_by:
      tests: ["[EST-003]"]
      review: ["estimator/src/force_estimator.cpp (fixed-size Eigen, no heap: ci/lint no-heap check)"]
  - id: EST-004
    text: >-
      On plants changed since their calibration (curve learned on the nominal plant; pad stiffness
      x0.8-1.2, motor friction x0.7-1.3, wear up to 0.3 mm, sensor noise x1-3), the estimator errs at most
      300 N RMS and 1500 N max with one drift at its end, 900 N RMS and 2100 N max for combinations and
      sampled plants, is healthy on the stated share of the ticks, and errs less than g(theta) wherever
      g(theta) errs by more than 2 kN; `emb-bench estimator` refuses a bad output folder before it runs.
    rationale: >-
      Issue 19 item 2: the accuracy per drift condition, with the by-position method beside it
      (estimator/MODEL.md, "Drifted plants").
    goals: [SG1]
    verified_by:
      tests: ["[EST-004]"]
  - id: EST-005
    text: >-
      The force-sensor cross-check (estimator/cross_check.hpp: tared reading minus the estimate, averaged
      in holds above 2 kN, 500 N for 50 ms trips) raises no alarm on any generated plant of the node's
      spec (every family and loop structure, both current controls) nor on any built-in scenario without
      a force-sensor fault; it detects a +/-750 N offset appearing in a hold at 5-25 kN on any such plant
      within 0.4 s, and on the calibrated plant +/-500 N at 20 kN within 0.8 s, +/-600 N at 5-20 kN within
      0.7 s and +/-750 N within 0.3 s, never before the offset appears; it detects a +/-5 % gain error
      appearing in a hold at 15-25 kN within 0.4 s on any such plant, and the node finds a +/-1 kN/s
      drift in a hold at 5-25 kN within 1.4 s on any such plant (by the cross-check, or FORCE_STUCK first
      where the loop's following of the drift freezes the reading; on the calibrated plant +/-3 % at 20-25 kN within 0.4 s, 250-2000 N/s
      within 2.6-0.7 s); bad parameters are named and an unusable sample never trips it. In the node a
      trip latches FORCE_IMPLAUSIBLE (FORCE_BY_POSITION): on the calibrated plant a 3 % gain error and
      +/-500 N at 20 kN and a 1 kN/s drift at 10 kN, every family and loop structure; it compares only
      in a settled hold (the reading within 500 N + 2.5 % of the tracked reference, no derating, the
      cascade off its limits).
    rationale: >-
      The plausibility band against g(theta) (1 kN + 15 %) misses offsets below 1.75-4 kN (issue 19
      item 3); estimator/MODEL.md, "Cross-check", gives the measured margins and why 500 N is not
      guaranteed on every plant, and why a drift can be found by FORCE_STUCK before the cross-check.
    goals: [SG1]
    verified_by:
      tests: ["[EST-005]"]
      properties: ["the cross-check raises no alarm on a healthy plant", "the cross-check detects a 750 N sensor offset within 0.4 s on any plant", "the cross-check detects a 5 % sensor gain error within 0.4 s on any plant", "a 1 kN/s sensor drift is found within 1.4 s on any plant"]
  - id: TGT-001
    text: >-
      The node built for the Cortex-M4F (preset cortex-m4) links without any heap or exception entry
      point, and run processor-in-the-loop against the host's plant it takes every supervisor decision
      (transition, fault) on the same base tick as the host's float32 build, settles every segment within
      1 ms of it and peaks within one force-sensor LSB (7.3 N); against the host's double build it takes
      the same decisions in the same order (each within 1 ms, the release at rest measured), settles
      within 1 ms and peaks within two LSB; for every force-law family in both loop structures. A
      firmware that is missing, is not one, or cannot be run is a named error, never a hang. (Not for
      runs that brake on the force estimate: its float rounding differs between libms, target/README.md.)
    rationale: >-
      The evidence above is of the host build; it carries over to the microcontroller only if the
      target build is shown to behave the same (issue 17; target/README.md).
    goals: [SG1, SG3]
    verified_by:
      pil: ["step15k", "clearance", "fault_force_offset", "hostile"]
  - id: TGT-002
    text: >-
      The node computed in float (EMB_REAL_FLOAT, the Cortex-M4F's single-precision arithmetic) takes,
      on every built-in scenario for every force-law family in both loop structures, the same supervisor
      transitions and faults in the same order as the double build, each within 1 ms (the release at rest
      measured, not gated), ends in the same state with the same segments, and peaks within two
      force-sensor LSB (14.6 N); a parameter beyond float's range is refused by name.
    rationale: >-
      The host's evidence is of the double build; the target computes in float, so the loss of precision
      must be shown not to change what the node decides (issue 17 item 2; docs/float32.md gives the
      fixes and why settling and the force trace are measured, not gated).
    goals: [SG1, SG3]
    verified_by:
      float32: ["every_scenario"]
