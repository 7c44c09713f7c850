"""The reference systems of the publications, one module each.

Every module offers the same three things, so the runner, the release and the tests treat
them alike:

- ``systems(fmu_dir) -> dict[str, ssp.System]``: every variant that ships as ``dist/<name>.ssp``
  (names are plain identifiers, unique across modules).
- ``reference(run, out) -> str``: runs the comparison with the paper with ``run(system, record=()) ->
  numpy record array`` (see ``cosim.master.simulate``), writes CSV and PNG files into the
  directory ``out`` and returns the printed table, our numbers beside the publication's.
- ``metrics(result) -> dict[str, float]`` and ``record(system) -> list[str]``: the numbers
  the module reports for one run, and the outputs (beyond the connected signals) a run must
  record for them; ``INTEROP_VARIANTS`` names the variants also run in libcosim;
- the module's own measuring functions, which ``tests/test_reference_<module>.py`` use to
  assert the paper's claims.
"""

MODULES = ("motorcycle", "truck", "quarter_car", "seat")
# What the main job runs (the two headline studies of the publications); the others run in the tests.
MAIN_JOB = ("motorcycle", "truck")
