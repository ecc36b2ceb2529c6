import sys

from gebt.cli import main

sys.exit(main())
