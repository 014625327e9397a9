"""vsl_client: the Python client of the vsl service. See docs/python.md."""
from .client import Campaign, CampaignReport, Client, Job, Sample, parse_csv
from .errors import JobFailed, Problem, VslError
from .specs import (Circular, Contact, CyclicTest, CyclicUndrained, Drained, Equilibrium,
                    Generation, LiquefactionCurve, Numerics, Program, Proportional, Protocol,
                    QConstant,
                    SampleSource, Sweep, Undrained, circular, cyclic_undrained, drained,
                    from_job, generate,
                    liquefaction_curve, packing, program, proportional, q_constant, stored, sweep,
                    undrained)

__all__ = [
    "Client", "Job", "Campaign", "CampaignReport", "Sample", "parse_csv",
    "VslError", "JobFailed", "Problem",
    "generate", "drained", "undrained", "q_constant", "cyclic_undrained", "proportional",
    "circular", "program", "liquefaction_curve", "sweep", "stored", "from_job", "packing",
    "Generation", "Drained", "Undrained", "QConstant", "CyclicUndrained", "Proportional",
    "Circular", "Program", "LiquefactionCurve", "Sweep", "CyclicTest", "Contact", "Numerics",
    "Equilibrium", "Protocol", "SampleSource",
]
