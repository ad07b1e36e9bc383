# The shore side (issue 3): mission commands, telemetry, recording.
