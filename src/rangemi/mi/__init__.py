"""The MI engine and its API (Algorithms 1 and 2, views, conditional bounds).

Modules, from the bottom up (each imports only the ones above it):

* :mod:`~rangemi.mi.noise` — range-noise models and their kernel tables;
* :mod:`~rangemi.mi.views` — field-of-view windows over the beam directions;
* :mod:`~rangemi.mi.engine` — the sweeps of parallel lines per direction
  (the documented inner API every MI call uses);
* :mod:`~rangemi.mi.distorted` — Algorithm 2 along one beam and on 1-D maps;
* :mod:`~rangemi.mi.plan` — :class:`~rangemi.mi.plan.SurfacePlan`, repeated
  surfaces of maps of one shape;
* :mod:`~rangemi.mi.information` — :func:`~rangemi.mi.information.mutual_information`
  and :func:`~rangemi.mi.information.beam_mutual_information`;
* :mod:`~rangemi.mi.conditional` — bounds on the conditional MI.

The public names are re-exported, flat, by :mod:`rangemi`; this package
imports nothing itself, so that importing one module loads only what it needs.
"""
