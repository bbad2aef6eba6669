"""``python -m strapdown.cli``: the command line."""
from . import main

main()
