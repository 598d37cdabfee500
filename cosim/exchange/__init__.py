"""Exchange with other tools: SSP out and in, the system FMU and its embedded master."""
