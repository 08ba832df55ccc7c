"""fibrotaxis: droplets moving on soft, fiber-reinforced solids (FEniCSx)."""

__version__ = "0.1.0"
