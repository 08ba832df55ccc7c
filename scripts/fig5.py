"""Fig. 5: the mechanism for a wetting droplet (θ = 75°, β = 60°): as Fig. 3 (same panels,
options and claims), the right triple point now displaced more.

    python scripts/fig5.py [--resolution fine] [--eps 20e-6] [--t-end 6] [--out results/fig5]
                           [--jobs N] [--ranks K] [--quick]
"""

import sys

from fig3 import mechanism

if __name__ == "__main__":
    sys.exit(mechanism("fig5", __doc__))
