"""``python -m synth.cli``: the ``synth`` command line."""

from synth.cli import main

if __name__ == "__main__":
    main()
