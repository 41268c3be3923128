# Scenarios that still fail against tools/conformance_server.py (PhysLayer + the suite's
# fixtures), run with `--suite all`. The whole active suite passes (logging, completions,
# elicitation and subscriptions included), and of the two pending scenarios so does
# json-schema-2020-12. Left:
server:
  - server-sse-polling  # pending (not in the active suite): needs a test_reconnection tool and an SSE event store for resumption; the HTTP app keeps no event store
