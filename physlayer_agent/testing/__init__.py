"""Test support that ships with the package, apart from product code: a loopback LLM server
that speaks each provider's HTTP API (``fake_llm``) and synthetic render inputs with known
motion (``synthetic_render``). Tests, benchmarks and cassette recording use them; nothing in
the pipeline imports them.
"""
