"""Config checks the JSON schema (config/schemas/config.schema.yaml) cannot make, run by
workflow/rules/common.smk before any job: unknown keys named with the closest known one
(the schema's own message dumps the whole schema), and the cross-key checks (every N_f
fits the scalar basis, a drawn level is one of the computed ones, a mesh file exists).
Each raises ValueError with a one-line message naming the key."""

from __future__ import annotations

import difflib
import os
from collections.abc import Mapping
from typing import Any

__all__ = ["check_config", "check_keys", "check_values", "unknown_keys", "load_yaml",
           "validate_config", "MOVED", "REMOVED"]

#: The flat keys of Figures 2-8 before they moved into a block per figure (an old
#: --configfile overlay is told where each went).
MOVED = {
    "sphere_levels": "fig03.levels", "fig03_n_scalars": "fig03.n_scalars",
    "n_scalar_default": "fig03.n_scalar_default", "ellipsoid_levels": "fig04.levels",
    "fig04_n_scalar": "fig04.n_scalar", "fig04_vector_basis_size": "fig04.vector_basis_size",
    "fig02_level": "fig02.level", "fig02_n_scalar": "fig02.n_scalar",
    "fig06_level": "fig06.level", "fig06_n_ds": "fig06.n_ds", "fig06_n_scalar": "fig06.n_scalar",
    "fig07_mesh": "fig07.mesh", "fig07_field": "fig07.field",
    "fig07_killing_fields": "fig07.killing_fields", "fig07_level": "fig07.level",
    "fig07_vector_basis_size": "fig07.vector_basis_size", "fig07_n_scalar": "fig07.n_scalar",
    "fig08_level": "fig08.level", "fig08_vector_basis_size": "fig08.vector_basis_size",
    "fig08_n_scalar": "fig08.n_scalar", "fig08_lams": "fig08.lams",
}

#: Keys that are no longer settings, and why (issue 22: the discretisation follows the
#: bases; the paper's variants are ablations of the experiments that compare them).
REMOVED = {
    "fluids.model": "the fluid model follows the bases' construction (gradient, rotated "
                    "gradients) and solves Poisson by Galerkin; the steady-state table "
                    "compares the paper's variants: fluids.steady.curls, fluids.steady.poisson",
}


def load_yaml(path: str | os.PathLike) -> Any:
    """A YAML file parsed with libyaml's safe loader (PyYAML's pure-Python one is some
    ten times slower, and the config schema is read at every snakemake start).

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    object
        Its contents (dicts, lists, numbers, strings), as ``yaml.safe_load`` gives them.

    Examples
    --------
    >>> from pathlib import Path
    >>> import covder
    >>> from covder.tools.workflow.checks import load_yaml
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> load_yaml(root / "config/schemas/config.schema.yaml")["$schema"]
    'https://json-schema.org/draft/2020-12/schema'
    """
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    with open(path, encoding="utf-8") as fh:
        return yaml.load(fh, Loader=loader)


def validate_config(cfg: dict[str, Any], schema: Mapping[str, Any]) -> dict[str, Any]:
    """Validate ``cfg`` against the JSON schema (draft 2020-12) and fill in the schema's
    defaults, in place: what ``snakemake.utils.validate(config, path)`` does, from a
    schema already parsed (snakemake's parses the file again with its pure-Python YAML
    reader, the slowest step of a dry run).

    Parameters
    ----------
    cfg : dict
        The config; missing keys with a ``default`` in the schema are set.
    schema : mapping
        The schema; ``$ref`` to its own ``$defs`` only.

    Returns
    -------
    dict
        ``cfg``.

    Raises
    ------
    ValueError
        ``config: <what is wrong>`` with the offending key's path and the schema rule,
        for the first violation.

    Examples
    --------
    >>> from covder.tools.workflow.checks import validate_config
    >>> schema = {"type": "object", "properties": {"n": {"type": "integer", "default": 3}}}
    >>> validate_config({}, schema)
    {'n': 3}
    >>> validate_config({"n": "many"}, schema)
    Traceback (most recent call last):
    ...
    ValueError: config: n: 'many' is not of type 'integer' ...
    """
    from jsonschema import Draft202012Validator, ValidationError, validators

    properties = Draft202012Validator.VALIDATORS["properties"]

    def set_defaults(validator, props, instance, node):
        # the jsonschema FAQ's recipe, as snakemake uses it: defaults first, then the rules
        if validator.is_type(instance, "object"):
            for key, sub in props.items():
                if "default" in sub:
                    instance.setdefault(key, sub["default"])
        yield from properties(validator, props, instance, node)

    filling = validators.extend(Draft202012Validator, {"properties": set_defaults})
    try:
        filling(schema).validate(cfg)
    except ValidationError as exc:
        where = ".".join(str(p) for p in exc.absolute_path) or "(top level)"
        raise ValueError(f"config: {where}: {exc.message}\n\n{exc}") from None
    return cfg


def check_config(cfg: dict[str, Any], schema: Mapping[str, Any]) -> dict[str, Any]:
    """Every check of the workflow's config, in the order workflow/rules/common.smk
    runs them: unknown keys (:func:`check_keys`), then the schema's types, ranges and
    defaults (:func:`validate_config`), then the cross-key checks (:func:`check_values`).

    Parameters
    ----------
    cfg : dict
        The merged config; the schema's defaults are filled in, in place.
    schema : mapping
        The config's JSON schema (config/schemas/config.schema.yaml, :func:`load_yaml`).

    Returns
    -------
    dict
        ``cfg``.

    Raises
    ------
    ValueError
        The first problem found, with its key.

    Examples
    --------
    >>> from pathlib import Path
    >>> import covder
    >>> from covder.tools.workflow.checks import check_config, load_yaml
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> schema = load_yaml(root / "config/schemas/config.schema.yaml")
    >>> cfg = load_yaml(root / "config/config.yaml")
    >>> cfg["fig03"] = {"level": [1, 2]}
    >>> check_config(cfg, schema)
    Traceback (most recent call last):
    ...
    ValueError: config: unknown key 'fig03.level' (did you mean 'fig03.levels'?)...
    """
    check_keys(cfg, schema)
    validate_config(cfg, schema)
    check_values(cfg)
    return cfg


def _resolve(schema: Mapping[str, Any], root: Mapping[str, Any]) -> Mapping[str, Any]:
    """``schema`` with a local ``$ref`` (``#/$defs/fluids``) followed."""
    while "$ref" in schema:
        node: Any = root
        for part in schema["$ref"].removeprefix("#/").split("/"):
            node = node[part]
        schema = node
    return schema


def unknown_keys(cfg: Mapping[str, Any], schema: Mapping[str, Any], prefix: str = "",
                 root: Mapping[str, Any] | None = None) -> list[tuple[str, list[str]]]:
    """Every key of ``cfg`` the schema does not know, with the known keys at its level.

    At any depth where the schema lists ``properties`` and allows no others.

    Parameters
    ----------
    cfg : mapping
        The config (or a block of it).
    schema : mapping
        The schema (or the block's).
    prefix : str, optional
        The dotted path of ``cfg``'s block.
    root : mapping, optional
        The whole schema (for ``$ref``; default ``schema``).

    Returns
    -------
    list of (str, list of str)
        ``(dotted key, known keys at its level)``.

    Examples
    --------
    >>> from pathlib import Path
    >>> import yaml
    >>> import covder
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> text = (root / "config/schemas/config.schema.yaml").read_text()
    >>> schema = yaml.load(text, yaml.CSafeLoader)
    >>> from covder.tools.workflow import unknown_keys
    >>> unknown_keys({"fig03": {"level": 1}}, schema)
    [('fig03.level', ['levels', 'n_scalars', 'n_scalar_default'])]
    """
    root = schema if root is None else root
    schema = _resolve(schema, root)
    props = schema.get("properties")
    if props is None or schema.get("additionalProperties", True) is not False:
        return []
    found = []
    for key, value in cfg.items():
        if key not in props:
            found.append((f"{prefix}{key}", list(props)))
        elif isinstance(value, Mapping):
            found += unknown_keys(value, props[key], f"{prefix}{key}.", root)
    return found


def check_keys(cfg: Mapping[str, Any], schema: Mapping[str, Any]) -> None:
    """Fail on an unknown (e.g. misspelt) key of the config, with a hint.

    ``config: unknown key 'fig03.level' (did you mean 'fig03.levels'?); known keys of
    fig03: ...``; a key of :data:`MOVED`: ``unknown key 'fig06_level' (now
    'fig06.level')``.

    Parameters
    ----------
    cfg : mapping
        The user's config.
    schema : mapping
        The config's JSON schema (config/schemas/config.schema.yaml).

    Returns
    -------
    None

    Raises
    ------
    ValueError
        On the first unknown key, in one line.

    Examples
    --------
    >>> from pathlib import Path
    >>> import yaml
    >>> import covder
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> text = (root / "config/schemas/config.schema.yaml").read_text()
    >>> schema = yaml.load(text, yaml.CSafeLoader)
    >>> from covder.tools.workflow import check_keys
    >>> check_keys({"fig03": {"levels": [1, 2]}}, schema)
    >>> check_keys({"fig03": {"level": 1}}, schema)
    Traceback (most recent call last):
    ...
    ValueError: config: unknown key 'fig03.level' (did you mean 'fig03.levels'?); known keys ...
    """
    unknown = unknown_keys(cfg, schema)
    if not unknown:
        return
    hints = []
    for dotted, known in unknown:
        if dotted in MOVED:
            hints.append(f"{dotted!r} (now {MOVED[dotted]!r})")
            continue
        if dotted in REMOVED:
            hints.append(f"{dotted!r} (removed: {REMOVED[dotted]})")
            continue
        parent, _, key = dotted.rpartition(".")
        close = difflib.get_close_matches(key, known, n=1)
        guess = f"{parent}.{close[0]}" if parent and close else (close[0] if close else None)
        hints.append(f"{dotted!r}" + (f" (did you mean {guess!r}?)" if guess else ""))
    parent = unknown[0][0].rpartition(".")[0]
    where = f" of {parent}" if parent else ""
    raise ValueError(f"config: unknown key {', '.join(hints)}; known keys{where}: "
                     f"{', '.join(unknown[0][1])}")


def _fits(cfg: Mapping[str, Any], key: str, value: int, size: int) -> None:
    if value > size:
        raise ValueError(f"config: {key} ({value}) exceeds scalar_basis_size ({size})")


def check_values(cfg: Mapping[str, Any]) -> None:
    """The cross-key checks the schema cannot make, on the validated config.

    Sizes that must fit ``scalar_basis_size``, the scan file's existence, the drawn
    levels being among the computed ones.

    Parameters
    ----------
    cfg : mapping
        The validated config (defaults filled in).

    Returns
    -------
    None

    Raises
    ------
    ValueError
        On the first failed check, in one line naming the keys.

    Examples
    --------
    >>> from pathlib import Path
    >>> import yaml
    >>> import covder
    >>> from covder.tools.workflow import check_values
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> cfg = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
    >>> check_values(cfg)
    >>> cfg["fig02"]["n_scalar"] = cfg["scalar_basis_size"] + 1
    >>> check_values(cfg)
    Traceback (most recent call last):
    ...
    ValueError: config: fig02.n_scalar (...) exceeds scalar_basis_size (...)
    """
    size = cfg["scalar_basis_size"]
    for key in ("fig02.n_scalar", "fig03.n_scalar_default", "fig04.n_scalar",
                "fig06.n_scalar", "fig07.n_scalar", "fig08.n_scalar"):
        block, name = key.split(".")
        _fits(cfg, key, cfg[block][name], size)
    too_big = [n for n in cfg["fig03"]["n_scalars"] if n > size]
    if too_big:
        raise ValueError(f"config: fig03.n_scalars {too_big} exceed scalar_basis_size ({size})")

    fluids = cfg["fluids"]
    too_big = [n for n in fluids["steady"]["n_scalars"] if n > size]
    if too_big:
        raise ValueError(f"config: fluids.steady.n_scalars {too_big} exceed "
                         f"scalar_basis_size ({size})")
    _fits(cfg, "fluids.periodic.n_scalar", fluids["periodic"]["n_scalar"], size)
    path = fluids["surfaces"]["scan"].get("file")
    if path is not None and not os.path.isfile(path):
        raise ValueError(f"config: fluids.surfaces.scan.file: no such mesh file {path!r} "
                         f"(relative paths are from {os.getcwd()})")

    c = cfg["curvature"]
    _fits(cfg, "curvature.spectrum_n_scalar", c["spectrum_n_scalar"], size)
    if c["drawn_level"] not in c["levels"].get(c["drawn_shape"], []):
        raise ValueError(f"config: curvature.drawn_level {c['drawn_level']} is not one of "
                         f"curvature.levels.{c['drawn_shape']}")
    if c["n_eigenvalues"] > c["spectrum_n_fields"]:
        raise ValueError(f"config: curvature.n_eigenvalues ({c['n_eigenvalues']}) exceeds "
                         f"curvature.spectrum_n_fields ({c['spectrum_n_fields']})")

    f = cfg["fullres"]
    if int(f["figure_level"]) not in [int(level) for level in f["levels"]]:
        raise ValueError(f"config: fullres.figure_level ({f['figure_level']}) is not one "
                         f"of fullres.levels {f['levels']}")

    from covder.tools.workflow.scans import check_scans

    check_scans(cfg)  # each of your scans loads (covder check) and fits its bases
