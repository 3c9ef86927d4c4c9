import sys

from ikgeo.cli import main

sys.exit(main())
