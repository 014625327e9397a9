"""Typed builders of job and campaign specs: `drained(p0_kPa=300, sample=generate(spheres=500))`.

Each builder is a dataclass with keyword-only fields named as the service names them, so a
misspelt field is a TypeError where it is typed, and a value of the wrong type (a string for a
number) is one too. A field left out (None) is left out of the JSON, so the service fills in its
default and the JSON is exactly what one would write by hand. Ranges are the service's to check:
`Client.validate` asks it. Nested blocks (contact, numerics, ...) take a builder or a dict, which
is read with the block's builder, so a dict's typo fails the same way.

Every field carries its JSON Schema type in its metadata; `vsl_client.schema` compares these
builders with the schemas the service serves (GET /api/openapi.json), in the test suite.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar


def _f(kind: str, required: bool = False, **extra):
    meta = {"type": kind, **extra}
    return field(metadata=meta) if required else field(default=None, metadata=meta)


def number(required=False):
    return _f("number", required)


def integer(required=False):
    return _f("integer", required)


def boolean():
    return _f("boolean")


def string():
    return _f("string")


def array(required=False):
    return _f("array", required)


def block(cls, required=False):
    """A nested object: a builder instance, or a dict read with `cls`."""
    return _f("object", required, block=cls)


def json_object(required=False):
    """An object passed as it is (a sweep's base spec: any job spec, builder or dict)."""
    return _f("object", required, spec=True)


def _check(owner: str, f: dataclasses.Field, v: Any):
    """`v` as the field's JSON type wants it; TypeError naming the field otherwise."""
    kind, where = f.metadata["type"], f"{owner}.{f.name}"
    if kind == "number" and isinstance(v, (int, float)) and not isinstance(v, bool):
        return v
    if kind == "integer" and isinstance(v, int) and not isinstance(v, bool):
        return v
    if kind == "boolean" and isinstance(v, bool):
        return v
    if kind == "string" and isinstance(v, str):
        return v
    if kind == "array" and not isinstance(v, (str, bytes, dict)) and hasattr(v, "__iter__"):
        return [x.tolist() if hasattr(x, "tolist") else x for x in v]
    if kind == "object":
        cls = f.metadata.get("block")
        if cls is not None:
            return cls.coerce(v, where)
        if isinstance(v, Block):
            return v
        if isinstance(v, dict):
            return v
    raise TypeError(f"{where} must be {'an' if kind[0] in 'aio' else 'a'} {kind}, "
                    f"got {type(v).__name__} {v!r:.60}")


class Block:
    """Base of the builders: dataclass fields, None meaning "the service's default"."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is not None:
                setattr(self, f.name, _check(type(self).__name__, f, v))

    @classmethod
    def coerce(cls, v, where: str):
        if isinstance(v, cls):
            return v
        if isinstance(v, dict):
            try:
                return cls(**v)
            except TypeError as e:
                raise TypeError(f"{where}: {e}") from None
        raise TypeError(f"{where} must be a {cls.__name__} or a dict, got {type(v).__name__}")

    def fields_json(self) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is not None:
                out[f.name] = _json_of(v)
        return out

    def to_json(self) -> dict:
        return self.fields_json()


def _json_of(v):
    if isinstance(v, Block):
        return v.to_json()
    if isinstance(v, list):
        return [_json_of(x) for x in v]
    if isinstance(v, dict):
        return {k: _json_of(x) for k, x in v.items()}
    return v


class JobSpec(Block):
    """A whole job spec: its kind and its fields."""

    kind: ClassVar[str] = ""

    def to_json(self) -> dict:
        return {"kind": self.kind, **self.fields_json()}


@dataclass(kw_only=True)
class Contact(Block):
    """The contact law (Table 1's parameters; stresses kPa, stiffness MPa)."""

    Ec_MPa: float | None = number()
    alpha_t: float | None = number()
    alpha_r: float | None = number()
    mu_min: float | None = number()
    mu_max: float | None = number()
    sigma_c_ref_kPa: float | None = number()
    eta_r: float | None = number()
    constant_mu: float | None = number()


@dataclass(kw_only=True)
class Numerics(Block):
    inertial_number: float | None = number()
    strain_rate: float | None = number()
    damping: float | None = number()
    dt_safety: float | None = number()
    density_scale: float | None = number()
    rotational_inertia_scale: float | None = number()
    skin_factor: float | None = number()
    threads: int | None = integer()
    records: int | None = integer()
    checkpoint_every_s: float | None = number()
    track_energy: bool | None = boolean()
    max_steps: int | None = integer()


@dataclass(kw_only=True)
class Equilibrium(Block):
    unbalanced: float | None = number()
    stress_tolerance: float | None = number()
    max_steps: int | None = integer()


@dataclass(kw_only=True)
class Protocol(Block):
    """The preparation's open choices (sample.generate.protocol)."""

    grading: str | None = string()
    rolling_in_steps_1_2: bool | None = boolean()
    step3_constant_mu: float | None = number()
    adhesion_ramp_strain: float | None = number()
    adhesion_lost_at_first_slip: bool | None = boolean()


@dataclass(kw_only=True)
class Generation(JobSpec):
    """A sample's generation: the job kind "generate", or a test's `sample=generate(...)`."""

    kind: ClassVar[str] = "generate"
    name: str | None = string()
    spheres: int | None = integer()
    seed: int | None = integer()
    psd: list | None = array()  # [[diameter_mm, mass_passing], ...]
    target_porosity: float | None = number()
    adhesion_kPa: float | None = number()
    p0_kPa: float | None = number()
    cloud_porosity: float | None = number()
    contact: Contact | None = block(Contact)
    numerics: Numerics | None = block(Numerics)
    equilibrium: Equilibrium | None = block(Equilibrium)
    protocol: Protocol | None = block(Protocol)


@dataclass(kw_only=True)
class SampleSource(Block):
    """Where a test's sample comes from: exactly one of a stored sample (`id`), the sample
    another job makes (`job`), a packing text (with its `consolidation`), or a generation."""

    id: int | None = integer()
    job: int | None = integer()
    packing: str | None = string()
    consolidation: Generation | None = block(Generation)
    generate: Generation | None = block(Generation)

    def __post_init__(self):
        super().__post_init__()
        given = [k for k in ("id", "job", "packing", "generate") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("a sample takes exactly one of id, job, packing, generate; got "
                             + (", ".join(given) or "none"))
        if self.consolidation is not None and self.packing is None:
            raise ValueError("sample.consolidation goes only with sample.packing")
        for g in (self.generate, self.consolidation):
            if g is not None and g.name is not None:
                raise ValueError("a sample's generation takes no name (name the job instead)")

    @classmethod
    def coerce(cls, v, where: str):
        if isinstance(v, Generation):
            return cls(generate=v)
        return super().coerce(v, where)

    def to_json(self) -> dict:
        out = self.fields_json()
        for key in ("generate", "consolidation"):
            if key in out:
                out[key].pop("kind", None)  # a generation block, not a job spec
        return out


@dataclass(kw_only=True)
class _Test(JobSpec):
    """The fields every element test has."""

    sample: SampleSource = block(SampleSource, required=True)
    name: str | None = string()
    p0_kPa: float | None = number()
    contact: Contact | None = block(Contact)
    numerics: Numerics | None = block(Numerics)
    equilibrium: Equilibrium | None = block(Equilibrium)
    # states of the sample stored along the loading (0..50; the end one always)
    snapshots: int | None = integer()


@dataclass(kw_only=True)
class Drained(_Test):
    kind: ClassVar[str] = "drained"
    axial_strain_max: float | None = number()


@dataclass(kw_only=True)
class Undrained(_Test):
    kind: ClassVar[str] = "undrained"
    axial_strain_max: float | None = number()


@dataclass(kw_only=True)
class QConstant(_Test):
    kind: ClassVar[str] = "q_constant"
    q_kPa: float = number(required=True)
    axial_strain_max: float | None = number()
    stress_rate_kPa_s: float | None = number()
    collapse_strain_rate_factor: float | None = number()
    collapse_strain: float | None = number()


@dataclass(kw_only=True)
class _CyclicFields(Block):
    """The cyclic test's own fields that a liquefaction campaign leaves to its `test`."""

    liquefaction_p_ratio: float | None = number()
    liquefaction_double_amplitude: float | None = number()
    instability_strain: float | None = number()
    softening_ratio: float | None = number()
    q_rate_kPa_s: float | None = number()


@dataclass(kw_only=True)
class CyclicUndrained(_Test, _CyclicFields):
    """Give the amplitude as q_cyc_kPa or as cyclic_stress_ratio = q_cyc / (2 p0)."""

    kind: ClassVar[str] = "cyclic_undrained"
    q_cyc_kPa: float | None = number()
    cyclic_stress_ratio: float | None = number()
    max_cycles: int | None = integer()

    def __post_init__(self):
        super().__post_init__()
        if (self.q_cyc_kPa is None) == (self.cyclic_stress_ratio is None):
            raise ValueError("cyclic_undrained takes exactly one of q_cyc_kPa and "
                             "cyclic_stress_ratio")


@dataclass(kw_only=True)
class Proportional(_Test):
    kind: ClassVar[str] = "proportional"
    b: float | None = number()
    strain_turning_points: list | None = array()


@dataclass(kw_only=True)
class Circular(_Test):
    kind: ClassVar[str] = "circular"
    I2_kPa: float = number(required=True)
    lode_start_deg: float | None = number()
    lode_end_deg: float | None = number()
    lode_rate_deg_s: float | None = number()


@dataclass(kw_only=True)
class Program(_Test):
    """A loading program: stages, each with a control per component ("11" ... "12") and its
    stop conditions, given as dicts as docs/programs.md writes them; or a preset
    ({"name": "cyclic_simple_shear", "csr": 0.1}), exactly one of the two."""

    kind: ClassVar[str] = "program"
    stages: list | None = array()
    preset: dict | None = json_object()


# ---- campaigns ----------------------------------------------------------------------------

@dataclass(kw_only=True)
class CyclicTest(_CyclicFields):
    """A liquefaction campaign's `test`: what its cyclic tests share (the campaign sets kind,
    sample, amplitude, max_cycles and name)."""

    p0_kPa: float | None = number()
    contact: Contact | None = block(Contact)
    numerics: Numerics | None = block(Numerics)
    equilibrium: Equilibrium | None = block(Equilibrium)
    snapshots: int | None = integer()


class CampaignSpec(JobSpec):
    """A whole campaign spec."""


@dataclass(kw_only=True)
class LiquefactionCurve(CampaignSpec):
    """One generation per seed (sample=generate(...)) or one stored sample (sample=stored(N)),
    and one cyclic undrained test per amplitude q_cyc / (2 p0) on each."""

    kind: ClassVar[str] = "liquefaction_curve"
    sample: SampleSource = block(SampleSource, required=True)
    amplitudes: list = array(required=True)
    name: str | None = string()
    executor: str | None = string()
    test: CyclicTest | None = block(CyclicTest)
    seeds: list | None = array()
    max_cycles: int | None = integer()


@dataclass(kw_only=True)
class Sweep(CampaignSpec):
    """The base spec once per row of dotted-path overrides ({"contact.mu_max": 0.8})."""

    kind: ClassVar[str] = "sweep"
    base: Any = json_object(required=True)
    rows: list = array(required=True)
    name: str | None = string()
    executor: str | None = string()


# The builders under the names the service gives the kinds.
generate = Generation
drained = Drained
undrained = Undrained
q_constant = QConstant
cyclic_undrained = CyclicUndrained
proportional = Proportional
circular = Circular
program = Program
liquefaction_curve = LiquefactionCurve
sweep = Sweep

JOB_BUILDERS = {c.kind: c for c in (Generation, Drained, Undrained, QConstant, CyclicUndrained,
                                    Proportional, Circular, Program)}
CAMPAIGN_BUILDERS = {c.kind: c for c in (LiquefactionCurve, Sweep)}


def stored(sample_id: int) -> SampleSource:
    """A sample stored in the service's database (a generation job's, GET /api/samples/ID)."""
    return SampleSource(id=sample_id)


def from_job(job) -> SampleSource:
    """The sample another job makes: the test waits for that job."""
    return SampleSource(job=int(getattr(job, "id", job)))


def packing(text: str, consolidation: Generation | dict | None = None) -> SampleSource:
    """A packing text (cell, then x y z r per sphere), consolidated as `consolidation` says."""
    return SampleSource(packing=text, consolidation=consolidation)


def spec_json(spec) -> dict:
    """The JSON of a builder, or a dict as it is."""
    if isinstance(spec, Block):
        return spec.to_json()
    if isinstance(spec, dict):
        return spec
    raise TypeError(f"a spec is a builder (drained(...), ...) or a dict, not {type(spec).__name__}")
