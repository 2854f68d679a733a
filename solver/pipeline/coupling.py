"""1D -> 2D coupling geometry: which stretch of the lesion segment the 2D model covers,
where Pa and Pd are measured, and where the 1D boundary values are taken.

On the lesion segment (x from its proximal end, m):

- proximal measuring point x_a = lesion start - ``PROXIMAL_DIAMETERS`` reference
  diameters (clipped to the segment): Pa;
- distal measuring point x_b = lesion end + ``DISTAL_DIAMETERS`` diameters
  (clipped): Pd, a few diameters distal as a pressure wire sits, past most of the
  pressure recovery;
- the 2D model covers [x_a, x_b] (the 2D geometry's ``segment_start`` and
  ``segment_end`` markers) plus straight extensions, ``INLET_DIAMETERS`` upstream and
  ``OUTLET_DIAMETERS`` downstream, so that its boundaries sit away from the
  measuring sections. The laminar jet of a severe lesion at hyperaemic flow can still
  be recirculating at the outlet (reattachment 10-25 diameters downstream). The 2D
  pressures are therefore referred to the far field by the momentum recovery still
  due at the outlet (``solver/pipeline/quasi_steady.py``). Past 12 diameters, the FFR
  of the 70 %/10 mm default case changes by 0.002 per further 8 diameters;
- the 2D inflow Q(t) is the 1D flow at the upstream end of the 2D domain and the
  2D outlet pressure p(t) the 1D pressure at its downstream end (the method paper's
  choice: flow in, pressure out). Where an extension reaches past the segment, the
  1D values at the segment end are used (the extension continues the same tube).

The 1D-only indices use the 1D pressures at the same x_a and x_b.
"""

from __future__ import annotations

from dataclasses import dataclass

from solver.geometry import StenosisProfile
from solver.serialisation import JsonDataclass

PROXIMAL_DIAMETERS: float = 1.0
DISTAL_DIAMETERS: float = 4.0
INLET_DIAMETERS: float = 1.0
OUTLET_DIAMETERS: float = 12.0


@dataclass(frozen=True)
class LesionWindow(JsonDataclass):
    """The lesion's stretch of segment and its measuring points (m on the segment)."""

    segment: str
    profile: StenosisProfile
    """The full-segment lesion profile (used by the 1D model)."""
    x_pa_m: float
    x_pd_m: float
    inlet_length_m: float
    outlet_length_m: float

    @property
    def x_inflow_m(self) -> float:
        """Where the 2D inflow is taken from the 1D solution."""
        return max(0.0, self.x_pa_m - self.inlet_length_m)

    @property
    def x_outflow_m(self) -> float:
        """Where the 2D outlet pressure is taken from the 1D solution."""
        return min(self.profile.segment_length_m, self.x_pd_m + self.outlet_length_m)

    def cropped_profile(self) -> StenosisProfile:
        """The profile restricted to [x_pa, x_pd], re-based so that x = 0 is x_pa."""
        p = self.profile
        return StenosisProfile(
            segment_length_m=self.x_pd_m - self.x_pa_m,
            r_prox_m=float(p.reference_radius(self.x_pa_m)),
            r_dist_m=float(p.reference_radius(self.x_pd_m)),
            diameter_reduction=p.diameter_reduction,
            lesion_length_m=p.lesion_length_m,
            lesion_center_m=p.lesion_center_m - self.x_pa_m,
            shape=p.shape,
        )


def lesion_window(segment: str, profile: StenosisProfile) -> LesionWindow:
    """Measuring points and 2D extensions for a lesion profile on its segment."""
    d_prox = 2.0 * float(profile.reference_radius(profile.lesion_start_m))
    d_dist = 2.0 * float(profile.reference_radius(profile.lesion_end_m))
    x_a = max(0.0, profile.lesion_start_m - PROXIMAL_DIAMETERS * d_prox)
    x_b = min(profile.segment_length_m, profile.lesion_end_m + DISTAL_DIAMETERS * d_dist)
    return LesionWindow(
        segment=segment,
        profile=profile,
        x_pa_m=x_a,
        x_pd_m=x_b,
        inlet_length_m=INLET_DIAMETERS * d_prox,
        outlet_length_m=OUTLET_DIAMETERS * d_dist,
    )
