# The onboard application (issue 7): setup, then a per-frame loop. Not written yet; see README.md.
