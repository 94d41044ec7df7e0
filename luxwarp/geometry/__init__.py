"""Host-side geometry: Shape entities -> object-space TriangleMesh / Quadric parts.

`shapes.build_shape(shape, base_dir, diagnostics)` is the entry point; `ply.read_ply`
reads PLY files; `quadrics_host` packs the records `luxwarp.kernels.quadrics` reads.
NumPy only (no Warp, no pyvista) so that importing luxwarp stays light.
"""
