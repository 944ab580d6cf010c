"""The numba kernels of the map readers (arrays and scalars only).

* :mod:`~rangemi.io.kernels.voxels` — the rays of a point cloud marked in a
  voxel grid (free where they cross, occupied where they end).
"""
