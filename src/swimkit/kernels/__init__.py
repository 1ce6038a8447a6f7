"""The compiled physics core of swimkit (numba): one implementation of every law and step.

Plain arrays and named bundles in, plain arrays out; this package imports only numpy, numba,
math and itself (a test enforces it). Modules, one concept each:

* :mod:`.bundles`: the named bundles (body, medium, joints, force terms, solver settings) and codes;
* :mod:`.geometry`: the link chain in the body frame, element geometry, SE(2) step;
* :mod:`.laws`: the media's resistive-force laws and the joints' torque laws;
* :mod:`.terms`: force terms beyond the medium (tow, tether), with the pose;
* :mod:`.linalg`: small dense solves;
* :mod:`.balance`: generalised force and the residual of the balance;
* :mod:`.newton`: the damped Newton iteration;
* :mod:`.stepper`: robust solve sequences and the time loops (pose inside the step);
* :mod:`.batch`: batched entry points for the friendly objects.

The friendly objects pack themselves into bundles (``kernel_spec()``); :mod:`swimkit.engine`
drives these kernels over threads and checks every result.

Hot-path conventions (they decide the speed, not the results): a thread's scratch arrays are
allocated once per kernel call (:class:`.bundles.Workspace`); the per-evaluation code receives
arrays rather than bundles and makes no further calls, so that numba needs no reference counting
there; the body's sums run over its straight segments (:mod:`.geometry`); every array handed in
is C-contiguous and writable (:func:`.bundles.kernel_array`: one compiled specialisation).
"""

from . import balance, batch, bundles, geometry, laws, linalg, newton, stepper, terms

__all__ = ["balance", "batch", "bundles", "geometry", "laws", "linalg", "newton", "stepper", "terms"]
