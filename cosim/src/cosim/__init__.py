"""Co-simulation of the reference systems: SSP files and a fixed-step FMPy master."""
