"""The whole aircraft: its SSP systems, trimmed start, scenarios and the ``aerofmu fly`` command."""
