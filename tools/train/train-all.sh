#!/usr/bin/env bash
# Trains fonav's shipped predictor models (eleven teachers, three distilled students, MPC-WTA's
# and MPC-SGAN's networks) into
# services/predictor/models/ (one thread, in the background: `nohup bash tools/train/train-all.sh &`). Resumable: a model whose .onnx
# exists is skipped, and a stopped one resumes from its per-epoch checkpoint.
# Sizes keep the whole set within ~1.5 h on one core of the 2-core development machine
# (~20 ms per sample-step at 64×64 on one thread).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash tools/python-env.sh
models=services/predictor/models
mkdir -p "$models" runs/datasets
for scene in warehouse hospital crossroad; do
    [[ -f runs/datasets/$scene/samples.csv ]] ||
        cargo run --release -q -p fonav -- dataset --scene "$scene" --seed 1 --out "runs/datasets/$scene"
done
train() { # scene loss samples epochs [output path, then extra fonav_train.train arguments]
    local scene=$1 loss=$2 samples=$3 epochs=$4 out=${5:-$models/$1-$2}
    shift $(($# < 5 ? $# : 5))
    [[ -f $out.onnx ]] && return 0
    mkdir -p "$(dirname "$out")"
    PYTHONPATH=tools/train .venv/bin/python -m fonav_train.train --dataset "runs/datasets/$scene" \
        --loss "$loss" --out "$out" --samples "$samples" --epochs "$epochs" --seed 1 --threads 1 "$@" 2>&1 |
        grep --line-buffered -v -e '^W[0-9]' -e 'torch.onnx'
    rm -f "$out.ckpt"
}
# The models the evaluations need first: warehouse and hospital ENLL (S1–S4), then Table II's.
train warehouse enll 6000 10
train crossroad enll 3000 5
train hospital enll 4000 6
for loss in nll kld bce; do train crossroad "$loss" 3000 5; done
for loss in bce kld; do train warehouse "$loss" 3000 4; done
for loss in kld bce; do train hospital "$loss" 2000 4; done
train warehouse nll 3000 4
# The comparison teachers keep their weights as float16 (half the size, same float32 compute):
# all shipped models must stay under 50 MB. The ENLL teachers behind fonav's own results stay
# float32, so the evaluations that chose them still hold bit for bit.
(cd tools/train && ../../.venv/bin/python -m fonav_train.compact \
    ../../$models/{crossroad-{nll,kld,bce},warehouse-{bce,kld,nll},hospital-{kld,bce}}.onnx)
# The distilled students (width 8: a quarter of the multiply-adds), the default networks where
# they passed the evaluation gate; each learns its teacher's maps beside the data, so it needs the
# teacher above. The warehouse one did not pass (long-term success 83 → 67 %): a candidate.
student() { # scene samples epochs [directory]
    train "$1" enll "$2" "$3" "${4:-$models}/$1-enll-student" --width 8 --teacher "$models/$1-enll.onnx"
}
student hospital 4000 12
student crossroad 3000 20
student warehouse 6000 10 "$models/candidates"
# The Table I baselines MPC-WTA and MPC-SGAN: warehouse for S1–S3, crossroad for Table II,
# hospital for the hospital suite.
baseline() { # kind scene [extra fonav_train.train_<kind> arguments]
    local kind=$1 scene=$2
    shift 2
    [[ -f $models/$scene-$kind.onnx ]] && return 0
    PYTHONPATH=tools/train .venv/bin/python -m "fonav_train.train_$kind" --dataset "runs/datasets/$scene" \
        --out "$models/$scene-$kind" --seed 1 --threads 1 "$@" 2>&1 |
        grep --line-buffered -E '^train_' | tee "$models/$scene-$kind.train.log"
}
baseline wta warehouse --samples 12000 --epochs 12
baseline sgan warehouse --samples 20000 --epochs 8
baseline wta crossroad --samples 3900 --epochs 20
baseline sgan crossroad --epochs 20
baseline wta hospital --samples 8000 --epochs 10
baseline sgan hospital --samples 16000 --epochs 8
echo "train-all: done"
