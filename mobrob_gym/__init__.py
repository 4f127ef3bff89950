"""mobrob_gym: mobile-robot path following under real localisation, as Gymnasium environments."""

__version__ = "0.1.0"
