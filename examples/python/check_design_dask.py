"""check-design on a Dask cluster: each simulated study is one task (ballistic.simulate_study),
and the figures come from all of them (ballistic.summarise_studies), as `ballistic check-design
CONFIG --json` prints them, to the last digit.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/check_design_dask.py \
        examples/study1-acceleration.toml --studies 40

This runs on a LocalCluster of --workers processes. On a cluster, the one line that makes the
client changes, e.g. Client("tcp://scheduler:8786"), or with dask-jobqueue
Client(SLURMCluster(cores=2, memory="4GB").scale(jobs=10)).
"""
import argparse
import functools
import json

from dask.distributed import Client, LocalCluster

import ballistic


def one_study(config, seed, participants, bootstrap, index):
    """Study `index` of the check, on whichever worker runs it (the module is imported there:
    a compiled function does not travel by pickle)."""
    import ballistic as on_worker
    return on_worker.simulate_study(config, seed, participants, index=index, bootstrap=bootstrap)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", help="study config (TOML)")
    parser.add_argument("--studies", type=int, default=20)
    parser.add_argument("--participants", type=int, default=12)
    parser.add_argument("--seed", type=int, default=None, help="the design's seed (default: the config's)")
    parser.add_argument("--bootstrap", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    study = functools.partial(one_study, args.config, args.seed, args.participants, args.bootstrap)
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        results = client.gather(client.map(study, range(args.studies)))
    print(json.dumps(ballistic.summarise_studies(args.config, results, args.participants), indent=2))


if __name__ == "__main__":
    main()
