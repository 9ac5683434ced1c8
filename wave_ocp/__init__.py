"""Command-line front end of wave-actuator-ocp (``wave-ocp``)."""
