"""RANS of the tail with OpenFOAM (2-D sections, 3-D duct): the CFD backend of the aerodynamic data.

One module per concern:

* :mod:`~tailglide.cfd.mesh` - gmsh meshes of one or two sections (quad boundary layer from a
  target y+, refined wake, circular far field, levels coarse/medium/fine) as arrays;
* :mod:`~tailglide.cfd.polymesh` - extrusion one cell thick and the OpenFOAM polyMesh files;
* :mod:`~tailglide.cfd.foam` - running OpenFOAM tools, reading ``checkMesh``;
* :mod:`~tailglide.cfd.case` - freestream from (V, H, alpha), boundary conditions, k-omega SST,
  schemes, force-coefficient function objects;
* :mod:`~tailglide.cfd.run` - ``simpleFoam`` serial or ``mpirun``, stopping on
  force-coefficient convergence, divergence detection;
* :mod:`~tailglide.cfd.results` - reading the force output, the table the simulator flies;
* :mod:`~tailglide.cfd.polar` - one shape over a list of angles (mesh once, a case per angle);
* :mod:`~tailglide.cfd.study` - grid convergence (Richardson extrapolation, Roache's GCI);
* :mod:`~tailglide.cfd.campaign` - a design of experiments as independent cases on Dask
  (one mesh per shape), resumable; :mod:`~tailglide.cfd.campaign_data` - designs in, samples
  (the format of :func:`tailglide.surrogate.doe.evaluate`) out;
* 3-D, the duct with side plates as a half model: :mod:`~tailglide.cfd.geometry3d` (the solid,
  one STL region per element), :mod:`~tailglide.cfd.snappy` (blockMesh + snappyHexMesh levels),
  :mod:`~tailglide.cfd.case3d` (symmetry plane, wall functions, full-span coefficients),
  :mod:`~tailglide.cfd.polar3d`, :mod:`~tailglide.cfd.study3d`, :mod:`~tailglide.cfd.campaign3d`;
* :mod:`~tailglide.cli.cfd` - ``tailglide cfd run | mesh | mesh-study | fields | campaign | mfk``
  (``--dimension 3`` for the 3-D route, :mod:`tailglide.cli.cfd3d`).

Needs ``pip install "tailglide[cfd]"`` (gmsh) and OpenFOAM v1912 (Debian ``openfoam``;
``.ci/cfd-setup`` installs both). Nothing here is imported by the rest of the package.

Typical use::

    from tailglide.geometry import DuctedTail
    from tailglide.cfd.polar import run_polar
    polar = run_polar("results/cfd", [0, 4, 8], tail=DuctedTail(), speed_m_s=60, altitude_m=500)
    # results/cfd/table.csv loads with tailglide.aero.loader.load_table
"""
