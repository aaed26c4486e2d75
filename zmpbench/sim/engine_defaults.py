"""The settings whose default depends on the physics engine, in one table: :data:`ENGINE_DEFAULTS`.

A field left at :data:`ENGINE_DEFAULT` in a settings part is filled in by
:class:`~zmpbench.sim.settings.WalkSettings` with its engine's value, so a walk always records the
concrete value it ran with. Changing ``engine`` in :meth:`~zmpbench.sim.settings.WalkSettings.replace`
moves every such field that still holds the old engine's default to the new engine's default; a
value set by the caller stays.

Why the engines differ (``docs/simulation.md``, "PyBullet speed against fidelity"):

* PyBullet's default is Bullet's direct (Dantzig) contact solver with a global constraint-force
  mixing of 1e-6 and Bullet's friction anchor on the feet, at a 2.5 ms step with the upper body
  locked. Its sequential-impulse solver at 100 iterations (the earlier default) leaves each step
  unconverged, +19 % on the fig9 walk's measured jerk and +63 % up the 15° slope against 1000
  iterations. The direct solver is exact at each step but its problem is singular with eight
  redundant rigid pad contacts: the mixing makes it well posed (a standing robot's pad forces
  then carry its weight, centred on its CoM, to 0.01 N and 0.01 mm), and the anchor holds a
  resting foot where it landed, which mixing alone lets creep on a slope. The fig9 walk then runs
  about 6x faster than before and within 1 % of the converged solver's jerk.
* MuJoCo's default stays its near-rigid contact at a 1 ms step with every joint servoed: at 2 ms
  its walks leave issue 12's tolerances.
"""

from __future__ import annotations

from typing import Any


class _EngineDefault:
    """The marker of a setting left to the engine's default: one object, which pickling and
    copying keep (``__reduce__`` names the module's :data:`ENGINE_DEFAULT`)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "ENGINE_DEFAULT"

    def __reduce__(self) -> str:
        return "ENGINE_DEFAULT"


#: A settings field's default that :class:`~zmpbench.sim.settings.WalkSettings` fills in from
#: :data:`ENGINE_DEFAULTS` for the walk's engine.
ENGINE_DEFAULT = _EngineDefault()

#: PyBullet's default physics step [s] and global constraint-force mixing (module docstring).
PYBULLET_PHYSICS_DT = 0.0025
PYBULLET_CFM = 1e-6

#: PyBullet's sequential-impulse contact (its default before the direct solver): what a contact
#: spring (``contact.stiffness``) needs, since Bullet's direct solver ignores the spring and
#: solves the contact as rigid.
PYBULLET_SEQUENTIAL_IMPULSE: dict[str, Any] = {
    "contact.solver": "si",
    "contact.cfm": 0.0,
    "contact.friction_anchor": False,
}
#: PyBullet's earlier default as a whole: the sequential-impulse contact at 1 ms with every joint
#: servoed (what the sections of ``docs/simulation.md`` measured before the direct solver used).
PYBULLET_EARLIER_DEFAULT: dict[str, Any] = {
    **PYBULLET_SEQUENTIAL_IMPULSE,
    "timing.physics_dt": 0.001,
    "servo.lock_upper_body": False,
}

#: engine -> dotted setting path -> that engine's default. MuJoCo keeps the PyBullet-only
#: contact settings at the sequential-impulse contact's values (Bullet's own defaults).
ENGINE_DEFAULTS: dict[str, dict[str, Any]] = {
    "pybullet": {
        "timing.physics_dt": PYBULLET_PHYSICS_DT,
        "servo.lock_upper_body": True,
        "contact.solver": "dantzig",
        "contact.cfm": PYBULLET_CFM,
        "contact.friction_anchor": True,
    },
    "mujoco": {
        "timing.physics_dt": 0.001,
        "servo.lock_upper_body": False,
        **PYBULLET_SEQUENTIAL_IMPULSE,
    },
}


def is_engine_default(value: Any) -> bool:
    """Whether ``value`` is the :data:`ENGINE_DEFAULT` marker."""
    return isinstance(value, _EngineDefault)
