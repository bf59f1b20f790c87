"""The supplier's path through the API with nothing but the generated Python client.

Run by scripts/test.sh against a server that tests/client/serve.py started (DECKVIB_URL):
store a cabin, then run modal (by cabin_id), transmissibility, nsm_sizing and a 1-DOF
nonlinear_transmissibility job, and read each typed result; then every kind of the contract's
`Kind` enum from its example (examples/<kind>.json). No hand-written model: every
request and response is a class openapi-python-client generated from openapi/openapi.json,
so a schema the server does not honour fails here (a response the client cannot parse into
its class raises).
"""

import json
import os
import sys
import time
from pathlib import Path

from deckvib_client import AuthenticatedClient, Client
from deckvib_client.api.cabins import create_cabin, get_cabin
from deckvib_client.api.jobs import create_job, get_job, get_report
from deckvib_client import models
from deckvib_client.models import (
    CabinResource,
    Kind,
    CabinSpec,
    Job,
    JobStatus,
    ModalRequest,
    ModalJobRequest,
    ModalReport,
    MountSpec,
    NonlinearTransmissibilityRequest,
    NonlinearTransmissibilityJobRequest,
    NonlinearTransmissibilityReport,
    NsmSizingRequest,
    NsmSizingJobRequest,
    NsmSizingReport,
    PointSpec,
    Problem,
    RangeSpec,
    Spacing,
    SweepSpec,
    IsolatorSpec,
    TransmissibilityRequest,
    TransmissibilityJobRequest,
    TransmissibilityReport,
)


def check(cond: bool, what: str) -> None:
    if not cond:
        print(f"smoke: FAILED: {what}", file=sys.stderr)
        sys.exit(1)
    print(f"smoke: ok: {what}")


def wait(client: Client, job: Job, timeout_s: float = 120.0) -> Job:
    deadline = time.monotonic() + timeout_s
    while True:
        j = get_job.sync(client=client, id=job.id)
        if not isinstance(j, Job):
            check(False, f"job {job.id} reads as a Job ({j})")
        if j.status in (JobStatus.SUCCEEDED, JobStatus.FAILED, JobStatus.CANCELLED):
            return j
        if time.monotonic() > deadline:
            check(False, f"job {job.id} finished within {timeout_s} s (status {j.status})")
        time.sleep(0.1)


def run(client: Client, request, report_class, what: str):
    job = create_job.sync(client=client, body=request)
    check(isinstance(job, Job), f"{what}: submitted")
    done = wait(client, job)
    check(done.status == JobStatus.SUCCEEDED, f"{what}: succeeded ({done.error})")
    report = get_report.sync(client=client, id=job.id)
    check(isinstance(report, report_class), f"{what}: report is a {report_class.__name__}")
    return report


def main() -> None:
    base = os.environ["DECKVIB_URL"]
    # serve.py started the server with an admin key (DECKVIB_API_KEY): the generated client
    # sends it as a bearer token, and without it the server answers 401 as documented.
    client = AuthenticatedClient(base_url=base, token=os.environ["DECKVIB_API_KEY"], raise_on_unexpected_status=True)
    anonymous = get_cabin.sync_detailed(client=Client(base_url=base), id="01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11")
    check(anonymous.status_code == 401 and isinstance(anonymous.parsed, Problem), "no key: a typed 401 Problem")

    mounts = [
        MountSpec(name=n, position_m=[x, y, 0.0], stiffness_n_per_m=[4.0e5, 4.0e5, 1.0e6], damping_ratio=0.05)
        for n, x, y in [("fl", 1.2, 1.0), ("fr", 1.2, -1.0), ("al", -1.2, 1.0), ("ar", -1.2, -1.0)]
    ]
    spec = CabinSpec(
        name="smoke cabin",
        mass_kg=4000.0,
        cog_m=[0.0, 0.0, 1.2],
        box_m=[3.0, 2.5, 2.4],
        mounts=mounts,
        points=[PointSpec(name="chair", position_m=[0.5, 0.0, 1.0])],
    )
    stored = create_cabin.sync(client=client, body=spec)
    check(isinstance(stored, CabinResource) and stored.revision == 1, "cabin stored at revision 1")
    again = get_cabin.sync(client=client, id=stored.id)
    check(isinstance(again, CabinResource) and again.spec.mass_kg == 4000.0, "cabin reads back")

    # A measured spectrum through the generated client: the JSON form of a CSV upload (the
    # client does not send text/csv bodies; docs of POST /api/v1/spectra).
    from deckvib_client.api.spectra import create_spectrum
    measured = models.SpectrumSpec.from_dict({
        "name": "smoke: cabin floor, cutting", "kind": "measured", "quantity": "velocity",
        "metric": "rms", "unit": "mm/s", "direction": "z", "measurement_point": "floor centre",
        "frequency_hz": [4.0, 8.0, 12.5], "value": [0.8, 1.6, 0.9],
    })
    sp = create_spectrum.sync(client=client, body=measured)
    check(isinstance(sp, models.SpectrumResource) and sp.revision == 1,
          "a measured spectrum stored through the generated client (JSON)")

    # modal, by reference to the stored cabin
    modal = run(client, ModalJobRequest(kind="modal", input_=ModalRequest(cabin_id=stored.id)), ModalReport, "modal")
    freqs = [m.frequency_hz for m in modal.result.modes]
    check(len(freqs) == 6 and all(f > 0 for f in freqs), f"modal: six positive natural frequencies {freqs}")

    # transmissibility, inline cabin, a log range
    tr = run(
        client,
        TransmissibilityJobRequest(
            kind="transmissibility",
            input_=TransmissibilityRequest(
                cabin=spec,
                frequencies_hz=RangeSpec(start=0.5, stop=50.0, points=40, spacing=Spacing.LOG),
            ),
        ),
        TransmissibilityReport,
        "transmissibility",
    )
    check(len(tr.result.frequencies_hz) == 40, "transmissibility: 40 frequencies")

    # nsm_sizing: one isolator
    nsm = run(
        client,
        NsmSizingJobRequest(
            kind="nsm_sizing",
            # examples/nsm_sizing.json (the thesis' prototype)
            input_=NsmSizingRequest(
                mass_kg=5.0,
                target_frequency_hz=1.0,
                main_stiffness_n_per_m=450.0,
                bar_length_m=0.1,
                secondary_stiffness_n_per_m=2000.0,
                stroke_m=0.03,
            ),
        ),
        NsmSizingReport,
        "nsm_sizing",
    )
    check(nsm.summary != "", "nsm_sizing: a summary")

    # nonlinear_transmissibility: the 1-DOF isolator, a short up-sweep
    nl = run(
        client,
        NonlinearTransmissibilityJobRequest(
            kind="nonlinear_transmissibility",
            input_=NonlinearTransmissibilityRequest(
                # examples/nonlinear_transmissibility.json (the thesis' §4.2 isolator)
                isolator=IsolatorSpec(
                    mass_kg=1000.0,
                    main_stiffness_n_per_m=78956.8,
                    secondary_stiffness_n_per_m=59217.6,
                    bar_length_m=0.3,
                    preload_compression_m=0.1,
                    damping_ratio=0.03,
                ),
                base_amplitudes_m=[0.005],
                frequencies_hz=[0.5, 1.0, 2.0],
                sweep=SweepSpec.UP,
            ),
        ),
        NonlinearTransmissibilityReport,
        "nonlinear_transmissibility",
    )
    curves = nl.result.curves
    check(len(curves) == 1 and len(curves[0].points) == 3, "nonlinear: one curve of three points")
    check(
        all(isinstance(p.transmissibility, float) and p.transmissibility > 0 for p in curves[0].points if p.converged),
        "nonlinear: every converged point has a positive transmissibility",
    )

    # A bad input is a typed Problem naming the field.
    bad = create_job.sync(
        client=client,
        body=TransmissibilityJobRequest(
            kind="transmissibility",
            input_=TransmissibilityRequest(cabin_id=stored.id, frequencies_hz=[1.0, 1.0e308]),
        ),
    )
    check(
        isinstance(bad, Problem) and bad.pointer == "/input/frequencies_hz/1",
        f"an absurd frequency is a Problem at its pointer ({getattr(bad, 'detail', bad)})",
    )
    # Every kind of the contract (the generated `Kind` enum) from its example
    # (examples/<kind>.json), through the generated `<Kind>JobRequest` and `<Kind>Report`.
    examples = Path(__file__).resolve().parents[2] / "examples"
    for kind in Kind:
        pascal = "".join(w.capitalize() for w in kind.value.split("_"))
        request_class = getattr(models, f"{pascal}JobRequest")
        report_class = getattr(models, f"{pascal}Report")
        example = json.loads((examples / f"{kind.value}.json").read_text())
        request = request_class.from_dict({"kind": kind.value, "input": example})
        report = run(client, request, report_class, f"{kind.value} (its example)")
        check(report.kind == kind.value and report.summary != "", f"{kind.value}: a typed report")

    print("smoke: all passed")


if __name__ == "__main__":
    main()
