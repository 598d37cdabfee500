"""The data cosim ships (its specs, FMU sources, effects catalogue and the benchmark's
truth): in a checkout, links to the repository's folders; in an installed package, copies.
Read them through `cosim.resources`."""
