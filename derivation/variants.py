"""Model variants: the options on the derivation and the registered variants.

A variant is the paper's model with options on the derivation (design.md,
"Models"; issue 12).  Each option is independent of the others and its
default is the paper's:

* ``contact``: ``paper`` — N = K_T delta (Eq. 4), negative when the tire
  would leave the ground; ``unilateral`` — N = K_T max(delta, 0): at and
  above the load N_min the paper's tire; below it the tire at N_min (Eq. 22
  at N_min, where the paper's constants are still > 0) whose road loads
  fade out as N / N_min, its patch sliding so that Eq. 11 carries the
  faded force (``model.light_load_tire_loads``); while the tire is airborne
  (delta <= 0) the road loads N, F_t, M_t, F_x vanish and the tire states
  follow the airborne law of ``model.airborne_tire_rates`` (the limit
  N -> 0 of the light-load law).  Three phases (``model.PHASES``: contact,
  light, airborne), each derived and generated on its own, told apart by
  the events delta = 0 and N = N_min.
* ``lateral_force``: ``linear`` — the paper's tire laws (Eqs. 7, 8, 11);
  ``friction`` — friction-limited: |F_t| < mu N and |M_t| < mu N mu1 C at
  every instant, the patch sliding instead of deflecting further
  (``model.friction_limited_tire_loads``); the paper's laws at small force.
* ``spin``: ``free`` — the paper's free spin (theta' an initial condition,
  F_x a prescribed parameter); ``rolling`` — the longitudinal slip force
  F_x = -C_kappa kappa (``model.longitudinal_slip``), the rolling
  resistance and a brake torque M_b on the wheel (``model.rolling_loads``):
  the spin follows the ground speed and braking is a torque.

Option values not derived yet are refused by ``ModelSpec`` with a message
naming the allowed ones.

``REGISTERED`` lists the variants ``make regenerate`` writes, one package
``generated/<name>/`` each.
"""
from dataclasses import asdict, dataclass

OPTIONS = {
    "contact": ("paper", "unilateral"),
    "lateral_force": ("linear", "friction"),
    "spin": ("free", "rolling"),
}
"""Each option and its allowed values, the paper's first."""

DESCRIPTIONS = {
    ("contact", "paper"): "N = K_T delta (Eq. 4), may go negative",
    ("contact", "unilateral"): "N = K_T max(delta, 0); below N_min the tire at N_min, "
                               "F_t and M_t faded by N/N_min; airborne: N = F_t = M_t = 0, "
                               "tire states relax (phases contact, light, airborne; "
                               "events: delta = 0, N = N_min)",
    ("lateral_force", "linear"): "the paper's linear tire laws (Eqs. 7, 8, 11)",
    ("lateral_force", "friction"): "friction-limited: |F_t| < mu N, |M_t| < mu N mu1 C, "
                                   "the patch slides",
    ("spin", "free"): "free spin, F_x prescribed",
    ("spin", "rolling"): "F_x = -C_kappa kappa (slip), rolling resistance f_r N, brake torque M_b",
}
"""One line per option value, for the banners and ``wheelshimmy.models.describe``."""


@dataclass(frozen=True)
class ModelSpec:
    """The options of one variant (see the module docstring)."""

    contact: str = "paper"
    lateral_force: str = "linear"
    spin: str = "free"

    def __post_init__(self):
        for option, allowed in OPTIONS.items():
            value = getattr(self, option)
            if value not in allowed:
                raise ValueError(f"model option {option} = {value!r} is not one of "
                                 f"{', '.join(allowed)}")

    @property
    def name(self) -> str:
        """``paper`` for the defaults, else the non-default values joined by ``_``
        (a Python identifier: the name of the generated package)."""
        changed = [value for option, value in self.options().items()
                   if value != OPTIONS[option][0]]
        return "_".join(changed) if changed else "paper"

    def options(self) -> dict:
        """The options as a dict, in the order of ``OPTIONS``."""
        values = asdict(self)
        return {option: values[option] for option in OPTIONS}

    def describe(self) -> str:
        """One line: the name and each option with its meaning."""
        return f"{self.name}: " + "; ".join(
            f"{option} = {value} ({DESCRIPTIONS[option, value]})"
            for option, value in self.options().items())


PAPER = ModelSpec()
REGISTERED = (PAPER, ModelSpec(contact="unilateral"), ModelSpec(lateral_force="friction"),
              ModelSpec(spin="rolling"))
"""The variants ``make regenerate`` writes, the paper's first."""
