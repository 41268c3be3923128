# Scenarios that still fail against tools/conformance_server.py (PhysLayer + the suite's
# fixtures). None: every scenario of the active suite passes (logging, completions,
# elicitation and subscriptions included). Keep the file so a regression shows as a failure.
server: []
