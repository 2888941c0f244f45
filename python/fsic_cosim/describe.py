"""An FMU's model description, read by the package's own reader (the importer's, in the
extension): its variables with their types, causality, start values, ranges and units.

For example ``describe("target/fmu/joint_plant.fmu")["J_l"]`` is the load inertia with its
start value, unit and range, and ``describe(path).start_values(["J_l", "k_belt"])`` the start
values of several variables at once.
"""

from __future__ import annotations

import dataclasses
from os import PathLike
from typing import Any, Dict, Iterable, Iterator, List, Optional, Tuple, Union

from ._native import UsageError, _describe


@dataclasses.dataclass(frozen=True)
class Variable:
    """One variable of a model description; ``None`` where the description leaves it out."""

    name: str
    value_reference: int
    #: FMI 2.0: "Real", "Integer", "Boolean", "String" or "Enumeration"; FMI 3.0: the element's
    #: name, "Float32", "Float64", "Int8" ... "UInt64", "Boolean", "String", "Binary" or
    #: "Enumeration"
    type: str
    causality: str
    variability: str
    initial: Optional[str]
    description: Optional[str]
    declared_type: Optional[str]
    start: Any
    min: Optional[Union[float, int]]
    max: Optional[Union[float, int]]
    nominal: Optional[float]
    unit: Optional[str]
    #: An FMI 3.0 array's sizes (structural parameters at their start values), its ``start``
    #: then a list of its values row-major; empty for a scalar.
    dimensions: Tuple[int, ...] = ()


@dataclasses.dataclass(frozen=True)
class ModelDescription:
    """A model description: the model's attributes and its variables by name, in order."""

    path: str
    fmi_version: str
    model_name: str
    guid: str
    description: Optional[str]
    generation_tool: Optional[str]
    #: The maths build of one of this project's FMUs (from ``generation_tool``), else None.
    build_id: Optional[str]
    variables: Dict[str, Variable]
    warnings: List[str]

    def __getitem__(self, name: str) -> Variable:
        try:
            return self.variables[name]
        except KeyError:
            raise UsageError(f"{self.path}: the model {self.model_name!r} has no variable {name!r}") from None

    def __iter__(self) -> Iterator[Variable]:
        return iter(self.variables.values())

    def __len__(self) -> int:
        return len(self.variables)

    def start_values(self, names: Iterable[str]) -> Dict[str, Any]:
        """The start values of ``names``; a variable without one is a :class:`UsageError`."""
        out: Dict[str, Any] = {}
        for name in names:
            v = self[name]
            if v.start is None:
                raise UsageError(f"{self.path}: {name} has no start value")
            out[name] = v.start
        return out


def describe(path: Union[str, PathLike[str]]) -> ModelDescription:
    """Reads the model description of the FMU at ``path`` (the archive is unpacked under the
    importer's limits and its XML checked; no binary is loaded). A file that is no readable
    FMU is an :class:`FmuLoadError` naming it."""
    data = _describe(path)
    variables = {v["name"]: Variable(**v) for v in data.pop("variables")}
    return ModelDescription(variables=variables, **data)


__all__ = ["ModelDescription", "Variable", "describe"]
