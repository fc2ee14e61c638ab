# End-to-end checks: executables run on presets and shipped data
