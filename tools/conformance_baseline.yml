# Conformance scenarios (npm @modelcontextprotocol/conformance) that do not apply to the
# PhysLayer server as shipped, so `conformance server --expected-failures` still fails on
# any *other* scenario. Every entry below calls a fixture the suite expects every server to
# have (tool `test_image_content`, resource `test://static-text`, prompt
# `test_simple_prompt`, ...). The applicable scenarios -- initialize, ping, logging/setLevel,
# completion/complete, tools/list, tool errors, resources/list, resource subscribe and
# unsubscribe, prompts/list, SSE streams and DNS-rebinding protection -- must pass.
# docs/mcp.md records the latest results.
server:
  - tools-call-image             # fixture tool test_image_content
  - tools-call-audio             # fixture tool test_audio_content
  - tools-call-embedded-resource # fixture tool test_embedded_resource
  - tools-call-mixed-content     # fixture tool test_multiple_content_types
  - tools-call-with-logging      # fixture tool test_tool_with_logging
  - tools-call-with-progress     # fixture tool test_tool_with_progress (PhysLayer's progress is tested in tests/test_server_stages.py)
  - tools-call-sampling          # fixture tool test_sampling
  - tools-call-elicitation       # fixture tool test_elicitation
  - elicitation-sep1034-defaults # fixture tool test_elicitation_sep1034_defaults
  - elicitation-sep1330-enums    # fixture tool test_elicitation_sep1330_enums
  - resources-read-text          # fixture resource test://static-text
  - resources-read-binary        # fixture resource test://static-binary
  - resources-templates-read     # fixture template test://template/{id}/data
  - prompts-get-simple           # fixture prompt test_simple_prompt
  - prompts-get-with-args        # fixture prompt test_prompt_with_arguments
  - prompts-get-embedded-resource # fixture prompt test_prompt_with_embedded_resource
  - prompts-get-with-image       # fixture prompt test_prompt_with_image
