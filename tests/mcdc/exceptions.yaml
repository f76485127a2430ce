# Reviewed MC/DC exceptions of the decision core and the monitors (tests/mcdc/gate.py, ci/mcdc).
# Each entry: file, line (of the decision's first token), condition (C1 = the leftmost, as
# llvm-cov numbers them), reason (why no test can show the condition deciding alone), reviewer.
# A condition a test can reach is closed with a test, not listed here (issue 16 item 1).
# An entry that no longer names an uncovered condition fails the gate (stale).
# None today: every condition of supervisor_core.c and monitors.cpp is shown by a test
# (tests/test_mcdc_supervisor.cpp closed the last seven).
exceptions: []
