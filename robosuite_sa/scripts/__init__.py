"""Console entry points (see ``[project.scripts]`` in pyproject.toml)."""

__all__: list[str] = []
