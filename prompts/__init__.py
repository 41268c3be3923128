"""Versioned prompt templates, shipped as package data (``physlayer_agent.prompts``)."""
