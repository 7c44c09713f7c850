"""The reference systems of the seeds, one module each.

Every module offers the same three things, so the runner, the release and the tests treat
them alike:

- ``systems(fmu_dir) -> dict[str, ssp.System]``: every variant that ships as ``dist/<name>.ssp``
  (names are plain identifiers, unique across modules).
- ``reference(run, out) -> str``: runs the seed comparison with ``run(system, record=()) ->
  numpy record array`` (see ``cosim.master.simulate``), writes CSV and PNG files into the
  directory ``out`` and returns the printed table, our numbers beside the seed's.
- ``metrics(result) -> dict[str, float]`` and ``record(system) -> list[str]``: the numbers
  the module reports for one run, and the outputs (beyond the connected signals) a run must
  record for them; ``INTEROP_VARIANTS`` names the variants also run in libcosim;
- the module's own measuring functions, which ``tests/test_reference_<module>.py`` use to
  assert the seed's claims.
"""

MODULES = ("motorcycle", "truck", "quarter_car", "seat")
# What the main job runs (the seeds' two headline studies); the others run in the tests.
MAIN_JOB = ("motorcycle", "truck")
