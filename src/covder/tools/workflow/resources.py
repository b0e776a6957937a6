"""Memory (MB) and wall-time (minutes) estimates of the workflow's jobs: :class:`Estimates`.

They become SLURM's ``--mem`` and ``-t`` (profiles/slurm), so they err on the large side:
2-4x the peaks measured on a 2-core machine (noted at each rule). The methods that take
``wildcards`` are resource functions of rules with a ``{level}`` (and ``{shape}``)
wildcard; the others give the value of a rule without wildcards.
"""

from __future__ import annotations

from typing import Any

from covder.tools.workflow.plan import Plan, n_faces

__all__ = ["Estimates"]


def _shape(wildcards: Any, shape: str | None) -> str | None:
    return shape if shape is not None else getattr(wildcards, "shape", None)


class Estimates:
    """The resource estimates of the workflow of one :class:`Plan`.

    Memory (MB) and wall time (minutes) per job, for the rules' ``resources:``.

    Parameters
    ----------
    plan : Plan
        The workflow's plan.

    Examples
    --------
    >>> from pathlib import Path
    >>> import yaml
    >>> import covder
    >>> from covder.tools.workflow import Estimates, Plan
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
    >>> est = Estimates(Plan(config))
    >>> est.mem_mb(1) >= 500
    True
    """

    def __init__(self, plan: Plan):
        self.plan = plan
        self.fluids = plan.fluids

    # ------------------------------------------------------------------ generic
    def mem_mb(self, level: int | str, base: int = 500, arrays: int = 5,
               columns: int | None = None, shape: str | None = None) -> int:
        """Memory of a job on a level-``level`` mesh.

        Memory of a job on a level-``level`` mesh: ``base`` for the interpreter and
        libraries plus ``arrays`` dense (faces x ``columns``) float64 arrays (eigensolver
        work space, basis functions; ``columns`` defaults to the shared N_f; pass
        ``3 * N_D`` for the (N_D, faces, 3) fields of a vector basis).

        Parameters
        ----------
        level : int or str
            The mesh level.
        base : int, optional
            MB of the interpreter and libraries.
        arrays : int, optional
            Dense (faces x ``columns``) float64 arrays.
        columns : int, optional
            Their columns (default: the shared N_f).
        shape : str, optional
            The mesh's shape (for its face count).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.mem_mb(3, arrays=0)  # the base alone
        500
        """
        columns = self.plan.scalar_size(level, shape) if columns is None else int(columns)
        return int(base + arrays * 8 * n_faces(level, shape) * columns / 1e6)

    def runtime_min(self, level: int | str, base: int = 5, seconds_per_mface_nf: float = 10.0,
                    shape: str | None = None, columns: int | None = None) -> int:
        """Wall time of a job on a level-``level`` mesh, with a margin.

        Wall time of a job on a level-``level`` mesh, from measured eigensolver times
        (about 50 s for 81,920 faces and N_f = 200), with a margin; ``columns`` is the
        N_f (default: the shared one).

        Parameters
        ----------
        level : int or str
            The mesh level.
        base : int, optional
            Minutes added.
        seconds_per_mface_nf : float, optional
            The eigensolver's seconds per million faces and N_f.
        shape : str, optional
            The mesh's shape.
        columns : int, optional
            The N_f (default: the shared one).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.runtime_min(1) >= 5
        True
        """
        columns = self.plan.scalar_size(level, shape) if columns is None else int(columns)
        return int(base + seconds_per_mface_nf * n_faces(level, shape) * columns / 1e6 / 60)

    def mem(self, *, arrays: int = 5, columns: int | None = None, extra: int = 0,
            shape: str | None = None):
        """Resource function: :meth:`mem_mb` of the wildcards' level (and shape) + ``extra``.

        Parameters
        ----------
        arrays, columns, shape : optional
            As in :meth:`mem_mb` (``shape`` default: the wildcards').
        extra : int, optional
            MB added.

        Returns
        -------
        callable
            ``wildcards -> int`` (MB).

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.mem(arrays=0, extra=100)(SimpleNamespace(level="3"))
        600
        """
        def mem_mb(wildcards: Any) -> int:
            """The estimate for one job."""
            return self.mem_mb(wildcards.level, arrays=arrays, columns=columns,
                               shape=_shape(wildcards, shape)) + extra
        return mem_mb

    def runtime(self, *, factor: int = 1, shape: str | None = None):
        """Resource function: ``factor`` x :meth:`runtime_min` of the wildcards' level.

        Parameters
        ----------
        factor : int, optional
        shape : str, optional
            The mesh's shape (default: the wildcards').

        Returns
        -------
        callable
            ``wildcards -> int`` (minutes).

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> wc = SimpleNamespace(level="1")
        >>> est.runtime(factor=2)(wc) == 2 * est.runtime_min(1)
        True
        """
        def runtime(wildcards: Any) -> int:
            """The estimate for one job."""
            return factor * self.runtime_min(wildcards.level, shape=_shape(wildcards, shape))
        return runtime

    # ------------------------------------------------------------------ bases
    def _fluid(self, wildcards: Any) -> bool:
        return self.plan.is_fluid_mesh(wildcards.shape, wildcards.level)

    def scalar_basis_mem(self, wildcards: Any) -> int:
        """Memory of compute_scalar_basis: the eigensolver's work space.

        compute_scalar_basis: the eigensolver's work space, 5 (faces x N_f) arrays.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``, ``size``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> wc = SimpleNamespace(shape="sphere", level="3", size="100", n_scalar="100")
        >>> est.scalar_basis_mem(wc) > 500
        True
        """
        size = int(wildcards.size)
        if self._fluid(wildcards):
            return int(600 + 5 * 8 * self._fluid_faces(wildcards.shape) * size / 1e6)
        return self.mem_mb(wildcards.level, columns=size, shape=wildcards.shape)

    def scalar_basis_runtime(self, wildcards: Any) -> int:
        """Wall time of compute_scalar_basis: :meth:`runtime_min` of its N_f.

        compute_scalar_basis: :meth:`runtime_min` of its N_f (the fluid surfaces: 30).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``, ``size``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> wc = SimpleNamespace(shape="sphere", level="3", size="100", n_scalar="100")
        >>> est.scalar_basis_runtime(wc) >= 5
        True
        """
        if self._fluid(wildcards):
            return 30
        return self.runtime_min(wildcards.level, shape=wildcards.shape,
                                columns=int(wildcards.size))

    def vector_basis_mem(self, wildcards: Any) -> int:
        """Memory of compute_vector_basis.

        compute_vector_basis: measured 1,023 MB peak at level 6 with N_D = 8 (two
        eigensolves plus the Whitney sharp), 523 MB and 19 s at level 5 with N_D = 300;
        the (N_D, faces, 3) fields and the N_D / 2 + 12 eigenvectors of each Laplacian
        add about 6 faces x 3 N_D arrays.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``, ``size``, ``n_scalar``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> wc = SimpleNamespace(shape="sphere", level="3", size="100", n_scalar="100")
        >>> est.vector_basis_mem(wc) > 500
        True
        """
        size, shape, level = int(wildcards.size), wildcards.shape, wildcards.level
        if self._fluid(wildcards):
            return int(600 + 12 * 8 * self._fluid_faces(shape) * size / 1e6)
        columns = self.plan.vector_scalar_size(shape, level, wildcards.n_scalar)
        return (self.mem_mb(level, arrays=10, columns=columns, shape=shape)
                + self.mem_mb(level, base=0, arrays=6, columns=3 * size, shape=shape))

    def vector_basis_runtime(self, wildcards: Any) -> int:
        """Wall time of compute_vector_basis: :meth:`runtime_min` x (1 + N_D / 100).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``, ``size``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> wc = SimpleNamespace(shape="sphere", level="3", size="100", n_scalar="100")
        >>> est.vector_basis_runtime(wc) >= 5
        True
        """
        if self._fluid(wildcards):
            return 60
        return (self.runtime_min(wildcards.level, shape=wildcards.shape)
                * (1 + int(wildcards.size) // 100))

    # ------------------------------------------------------------------ design
    def design_mem(self, wildcards: Any) -> int:
        """Memory of run_design_killing / run_design_smoothest on ``wildcards.shape``.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``: a key of config design.shapes).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.design_mem(SimpleNamespace(shape=next(iter(config["design"]["shapes"])))) > 500
        True
        """
        shape = wildcards.shape
        return self.mem_mb(self.plan.design_level(shape), arrays=8, columns=600,
                           shape=shape) + 500

    def design_runtime(self, wildcards: Any) -> int:
        """Wall time of run_design_killing / run_design_smoothest (its level's runtime_min).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``: a key of config design.shapes).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.design_runtime(SimpleNamespace(shape=next(iter(config["design"]["shapes"])))) >= 5
        True
        """
        shape = wildcards.shape
        return self.runtime_min(self.plan.design_level(shape), shape=shape)

    # ------------------------------------------------------------------ per-face jobs
    def curvature_runtime(self, wildcards: Any) -> int:
        """Wall time of run_curvature_mesh.

        run_curvature_mesh: measured 2 s for the level-6 ellipsoid.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.curvature_runtime(SimpleNamespace(shape="ellipsoid", level="6")) > 0
        True
        """
        return 5 + n_faces(wildcards.level, wildcards.shape) // 100_000

    def fullres_runtime(self, wildcards: Any) -> int:
        """Wall time of run_fullres_sphere.

        run_fullres_sphere: measured 36 s at level 5, 103 s at level 6.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> fine, coarse = SimpleNamespace(level="6"), SimpleNamespace(level="3")
        >>> est.fullres_runtime(fine) > est.fullres_runtime(coarse)
        True
        """
        return 5 + n_faces(wildcards.level) // 4000

    # ------------------------------------------------------------------ fluids
    def _fluid_faces(self, shape: str) -> int:
        """Face-count estimate of a fluid surface: exact for the torus and the sphere, the
        raw scan's count (an upper bound after remeshing) for the scan."""
        if shape in ("torus", "sphere"):
            return n_faces(self.fluids["surfaces"][shape]["level"], shape)
        return n_faces(0, "scan")

    @staticmethod
    def fluid_mem_mb(faces: int, n_vector: int, n_scalar: int) -> int:
        """Memory of a fluid run of a reduced model.

        Memory of a fluid run: the reduced tensor D̂ (k N² doubles), the rotated
        gradients and gradients (6 F N), the vector fields (3 F k) and work space.

        Parameters
        ----------
        faces : int
            F.
        n_vector : int
            k = N_D.
        n_scalar : int
            N = N_f.

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> Estimates.fluid_mem_mb(20_480, 100, 100) < Estimates.fluid_mem_mb(20_480, 200, 100)
        True
        """
        doubles = n_vector * n_scalar**2 + 6 * faces * n_scalar + 6 * faces * n_vector
        return int(600 + 8 * doubles / 1e6)

    @staticmethod
    def fluid_runtime_min(faces: int, n_vector: int, n_scalar: int, steps: int = 1000) -> int:
        """Wall time of a fluid run of a reduced model.

        Wall time of a fluid run: building D̂ (measured ~10-14 s for F N² k = 6e10 on
        a shared 2-core machine) plus the steps and the frames, with a margin.

        Parameters
        ----------
        faces : int
            F.
        n_vector : int
            k = N_D.
        n_scalar : int
            N = N_f.
        steps : int, optional
            Time steps.

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> Estimates.fluid_runtime_min(20_480, 100, 100) >= 1
        True
        """
        return int(10 + 4 * (faces * n_scalar**2 * n_vector / 6e10 * 14
                             + steps * n_vector * n_scalar**2 / 3e6 * 3e-3) / 60)

    def steady_mem(self, wildcards: Any) -> int:
        """Memory of run_fluid_steady_states: scalar bases only.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.steady_mem(SimpleNamespace(level="3")) > 500
        True
        """
        return self.fluid_mem_mb(n_faces(wildcards.level), 0,
                                 max(self.fluids["steady"]["n_scalars"]))

    def steady_runtime(self, wildcards: Any) -> int:
        """Wall time of run_fluid_steady_states: a minute per 4,000 faces, at least 5.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.steady_runtime(SimpleNamespace(level="1"))
        5
        """
        return max(5, n_faces(wildcards.level) // 4000)

    def periodic_mem(self, wildcards: Any) -> int:
        """Memory of run_fluid_periodic: :meth:`fluid_mem_mb` of Figure 13's N_D and N_f.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.periodic_mem(SimpleNamespace(level="3")) > 0
        True
        """
        p = self.fluids["periodic"]
        return self.fluid_mem_mb(n_faces(wildcards.level), p["vector_basis_size"], p["n_scalar"])

    def periodic_runtime(self, wildcards: Any) -> int:
        """Wall time of run_fluid_periodic: :meth:`fluid_runtime_min` of about 6,000 steps.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.periodic_runtime(SimpleNamespace(level="3")) >= 1
        True
        """
        p = self.fluids["periodic"]
        return self.fluid_runtime_min(n_faces(wildcards.level), p["vector_basis_size"],
                                      p["n_scalar"], steps=6000)

    def viscosity_mem(self, wildcards: Any) -> int:
        """Memory of run_fluid_viscosity: :meth:`fluid_mem_mb` with the deformation form's N_f.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.viscosity_mem(SimpleNamespace(level="3")) > 0
        True
        """
        return self.fluid_mem_mb(n_faces(wildcards.level),
                                 self.fluids["periodic"]["vector_basis_size"],
                                 self.fluids["viscosity"]["n_scalar"])

    def viscosity_runtime(self, wildcards: Any) -> int:
        """Wall time of run_fluid_viscosity: one run per (ν > 0, operator, method).

        One period is about 1000 steps of 0.01; one run per (ν > 0, operator, method).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.viscosity_runtime(SimpleNamespace(level="3")) >= 1
        True
        """
        v = self.fluids["viscosity"]
        runs = len(v["methods"]) * (1 + len(v["viscosities"]) * len(v["operators"]))
        return self.fluid_runtime_min(n_faces(wildcards.level),
                                      self.fluids["periodic"]["vector_basis_size"],
                                      self.fluids["periodic"]["n_scalar"], steps=1000 * runs)

    def vortex_mem(self, surface: str) -> int:
        """Memory of run_fluid_vortices_{surface}: one fluid model for all of the surface's runs.

        Parameters
        ----------
        surface : str
            One of :data:`FLUID_SURFACES`.

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.vortex_mem("torus") > 0
        True
        """
        spec = self.fluids["surfaces"][surface]
        return self.fluid_mem_mb(self._fluid_faces(self.plan.fluid_mesh(surface)[0]),
                                 spec["vector_basis_size"], spec["n_scalar"])

    def vortex_view_mem(self, wildcards: Any) -> int:
        """Memory of view_fluid_vortices: the run's basis fields twice over.

        view_fluid_vortices: the run's basis fields (N_D, faces, 3) twice over (loaded
        and the velocity frames built from them).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``run``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.vortex_view_mem(SimpleNamespace(run=Plan(config).vortex_runs()[0])) > 0
        True
        """
        surface = self.fluids["vortices"][wildcards.run]["surface"]
        size = self.fluids["surfaces"][surface]["vector_basis_size"]
        faces = self._fluid_faces(self.plan.fluid_mesh(surface)[0])
        return int(600 + 3 * 8 * faces * 3 * size / 1e6)

    def vortex_runtime(self, surface: str) -> int:
        """Wall time of run_fluid_vortices_{surface}: the sum over the surface's runs.

        Parameters
        ----------
        surface : str
            One of :data:`FLUID_SURFACES`.

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Estimates, Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
        >>> est = Estimates(Plan(config))
        >>> est.vortex_runtime("torus") >= 1
        True
        """
        spec = self.fluids["surfaces"][surface]
        step = self.fluids["integrators"]["time_step"]
        faces = self._fluid_faces(self.plan.fluid_mesh(surface)[0])
        return sum(self.fluid_runtime_min(faces, spec["vector_basis_size"], spec["n_scalar"],
                                          steps=int(self.fluids["vortices"][r]["t_end"] / step))
                   for r in self.plan.vortex_runs(surface))

