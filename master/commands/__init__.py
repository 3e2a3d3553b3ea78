"""The engine's commands of the ``exocosim`` command line, one module each: ``add_arguments`` fills
its subparser, ``command`` runs it and returns the exit code (errors are raised as
:class:`master.errors.ExocosimError` and reported by :mod:`master.cli`)."""
