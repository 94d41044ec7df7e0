"""`python -m luxwarp SCENE.lxs [options]`: see luxwarp.cli."""

import sys

from luxwarp.cli import main

if __name__ == "__main__":
    sys.exit(main())
