# Scenarios that still fail against tools/conformance_server.py (PhysLayer + the suite's
# fixtures): capabilities PhysLayer does not use. Everything else in the active suite passes.
server:
  - logging-set-level            # no logging capability (logging through ctx is deprecated in the SDK)
  - tools-call-with-logging      # same
  - completion-complete          # no argument completion
  - tools-call-elicitation       # PhysLayer never asks the user mid-call
  - elicitation-sep1034-defaults # same
  - elicitation-sep1330-enums    # same
  - resources-subscribe          # artifacts are written once per tool call; no subscriptions
  - resources-unsubscribe        # same
