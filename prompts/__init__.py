"""Versioned prompt templates, shipped as package data (``physlayer_agent.prompts``)."""

# The template set in use: files are named <name>_<version>.txt. Bump it (and add the new
# files beside the old ones) whenever a template's wording changes, so transcripts and
# recorded replies say which prompt they came from.
PROMPT_VERSION = "v1"
