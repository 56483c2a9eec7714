"""Wind: steady profiles, Dryden turbulence and discrete gusts, for the flight models."""

from tailglide.wind.field import Gust, WindField
from tailglide.wind.profile import SteadyWind, load_wind_table

__all__ = ["Gust", "SteadyWind", "WindField", "load_wind_table"]
