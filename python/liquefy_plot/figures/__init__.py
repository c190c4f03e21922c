"""One file per result type, named after it (``lab.py`` for result_type "lab"), each
declaring ``FIGURES = [Figure(name, make), ...]``. See liquefy_plot/__init__.py."""
