import sys

from genrob.cli import main

sys.exit(main())
