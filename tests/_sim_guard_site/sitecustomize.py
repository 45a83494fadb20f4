"""In a Python process started by a test without the ``sim`` or ``render`` marker (see
tests/sim_guard.py): refuse what the test may not do, once mujoco is imported.

Imports nothing beyond the standard library until then, so a probe of ``sys.modules`` (the
assistance core's purity test) sees what it would see without this file.
"""

import os

if os.environ.get("ROBOSUITE_SA_TEST_NO_SIM") or os.environ.get("ROBOSUITE_SA_TEST_NO_RENDER"):
    import importlib.abc
    import importlib.util
    import sys

    class _GuardMujoco(importlib.abc.MetaPathFinder):
        """Finds ``mujoco`` as usual and installs the guard when it has been executed."""

        def find_spec(self, name, path=None, target=None):
            if name != "mujoco":
                return None
            sys.meta_path.remove(self)
            spec = importlib.util.find_spec("mujoco")
            if spec is None or spec.loader is None:
                return spec
            exec_module = spec.loader.exec_module

            def exec_and_guard(module):
                exec_module(module)
                where = os.path.join(os.path.dirname(os.path.dirname(__file__)), "sim_guard.py")
                guard_spec = importlib.util.spec_from_file_location("_sim_guard", where)
                guard = importlib.util.module_from_spec(guard_spec)
                guard_spec.loader.exec_module(guard)
                guard.install(
                    module,
                    sim=not os.environ.get(guard.NO_SIM),
                    render=not os.environ.get(guard.NO_RENDER),
                    test=os.environ.get(guard.NO_SIM) or os.environ.get(guard.NO_RENDER),
                )

            spec.loader.exec_module = exec_and_guard
            return spec

    sys.meta_path.insert(0, _GuardMujoco())
