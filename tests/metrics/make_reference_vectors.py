#!/usr/bin/env python3
"""Dev-time generator of the metric reference vectors in tests/metrics/data/.

Run with Debian's python3 (python3-numpy, python3-scipy, python3-mir-eval):
    /usr/bin/python3 tests/metrics/make_reference_vectors.py

Writes float32 WAV signal pairs and expected.json with the values the established
implementations give:
  * SDR: mir_eval.separation.bss_eval_sources (the real mir_eval 0.7 package, Debian's).
  * STOI/ESTOI: pystoi is not installable here (no PyPI), so this script re-states pystoi 0.4's
    algorithm in numpy, step by step from its documented behaviour (docs/design.md §6.2),
    using scipy.signal.resample_poly with the Octave-designed window exactly as pystoi's
    resample_oct does. It is an independent second implementation of the C++ code, sharing no
    code with it.
  * SI-SDR: numpy, zero-mean, no epsilon.
The C++ tests only read the files; they never need python.
"""
import json
import os

import numpy as np
import scipy.io.wavfile
import scipy.signal
import mir_eval

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data")
EPS = np.finfo("float").eps


# ---------------------------------------------------------------- pystoi 0.4 restated
def resample_window_oct(p, q):
    g = np.gcd(p, q)
    p //= g
    q //= g
    rejection_db = 60.0
    fc = 1.0 / (2 * max(p, q))
    roll_off = fc / 10
    L = int(np.ceil((rejection_db - 8) / (28.714 * roll_off)))
    t = np.arange(-L, L + 1)
    ideal = 2 * p * fc * np.sinc(2 * fc * t)
    beta = 0.1102 * (rejection_db - 8.7)
    return np.kaiser(2 * L + 1, beta) * ideal


def resample_oct(x, p, q):
    h = resample_window_oct(p, q)
    return scipy.signal.resample_poly(x, p, q, window=h / np.sum(h))


def hann_stoi(n):
    return np.hanning(n + 2)[1:-1]


def thirdoct(fs, nfft, num_bands, min_freq):
    f = np.linspace(0, fs, nfft + 1)[: nfft // 2 + 1]
    k = np.arange(num_bands).astype(float)
    lo = min_freq * np.power(2.0, (2 * k - 1) / 6)
    hi = min_freq * np.power(2.0, (2 * k + 1) / 6)
    obm = np.zeros((num_bands, len(f)))
    for i in range(num_bands):
        a = np.argmin(np.square(f - lo[i]))
        b = np.argmin(np.square(f - hi[i]))
        obm[i, a:b] = 1
    return obm


def remove_silent_frames(x, y, dyn_range=40, framelen=256, hop=128):
    w = hann_stoi(framelen)
    xf = np.array([w * x[i:i + framelen] for i in range(0, len(x) - framelen, hop)])
    yf = np.array([w * y[i:i + framelen] for i in range(0, len(x) - framelen, hop)])
    e = 20 * np.log10(np.linalg.norm(xf, axis=1) + EPS)
    mask = (np.max(e) - dyn_range - e) < 0
    xf, yf = xf[mask], yf[mask]

    def ola(frames):
        n = (len(frames) - 1) * hop + framelen
        out = np.zeros(n)
        for i, fr in enumerate(frames):
            out[i * hop:i * hop + framelen] += fr
        return out

    return ola(xf), ola(yf)


def stft(x, win=256, nfft=512, hop=128):
    w = hann_stoi(win)
    return np.array([np.fft.rfft(w * x[i:i + win], n=nfft) for i in range(0, len(x) - win, hop)])


def row_col_normalize(x):
    x = x - np.mean(x, axis=-1, keepdims=True)
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    x = x / np.where(n > 0, n, 1)
    x = x - np.mean(x, axis=1, keepdims=True)
    n = np.linalg.norm(x, axis=1, keepdims=True)
    return x / np.where(n > 0, n, 1)


def stoi(x, y, fs, extended=False):
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if fs != 10000:
        g = np.gcd(10000, fs)
        x = resample_oct(x, 10000 // g, fs // g)
        y = resample_oct(y, 10000 // g, fs // g)
    x, y = remove_silent_frames(x, y)
    obm = thirdoct(10000, 512, 15, 150)
    xt = np.sqrt(obm @ np.square(np.abs(stft(x).T)))
    yt = np.sqrt(obm @ np.square(np.abs(stft(y).T)))
    N = 30
    if xt.shape[-1] < N:
        return 1e-5
    xs = np.array([xt[:, m - N:m] for m in range(N, xt.shape[1] + 1)])
    ys = np.array([yt[:, m - N:m] for m in range(N, xt.shape[1] + 1)])
    if extended:
        xn = row_col_normalize(xs)
        yn = row_col_normalize(ys)
        return float(np.sum(xn * yn / N) / xn.shape[0])
    norm = np.linalg.norm(xs, axis=2, keepdims=True) / (np.linalg.norm(ys, axis=2, keepdims=True) + EPS)
    yp = np.minimum(ys * norm, xs * (1 + 10 ** (15 / 20)))
    yp = yp - np.mean(yp, axis=2, keepdims=True)
    xs = xs - np.mean(xs, axis=2, keepdims=True)
    yp /= np.linalg.norm(yp, axis=2, keepdims=True) + EPS
    xs /= np.linalg.norm(xs, axis=2, keepdims=True) + EPS
    return float(np.sum(yp * xs) / (xs.shape[0] * xs.shape[1]))


def si_sdr(s, y):
    s = np.asarray(s, dtype=np.float64) - np.mean(s)
    y = np.asarray(y, dtype=np.float64) - np.mean(y)
    a = np.dot(y, s) / np.dot(s, s)
    return float(10 * np.log10(np.sum((a * s) ** 2) / np.sum((y - a * s) ** 2)))


def sdr(s, y):
    v = mir_eval.separation.bss_eval_sources(np.asarray(s, np.float64)[None, :], np.asarray(y, np.float64)[None, :])
    return float(v[0][0])


# ---------------------------------------------------------------- signals
def speech_like(rng, fs, seconds):
    """Voiced syllables (harmonics under formant envelopes), fricative bursts, silent gaps."""
    n = int(fs * seconds)
    t = np.arange(n) / fs
    out = np.zeros(n)
    pos = int(0.15 * fs)
    while pos < n - int(0.1 * fs):
        dur = int(rng.uniform(0.12, 0.3) * fs)
        dur = min(dur, n - pos)
        tt = t[pos:pos + dur] - t[pos]
        f0 = rng.uniform(95, 210) * (1 + 0.1 * np.sin(2 * np.pi * rng.uniform(2, 5) * tt))
        phase = 2 * np.pi * np.cumsum(f0) / fs
        formants = rng.uniform([300, 900, 2200], [800, 1800, 3200])
        seg = np.zeros(dur)
        for h in range(1, 40):
            fh = h * np.mean(f0)
            if fh > 0.45 * fs:
                break
            gain = sum(np.exp(-0.5 * ((fh - f) / 120.0) ** 2) for f in formants) + 0.02
            seg += gain / h ** 0.5 * np.sin(h * phase + rng.uniform(0, 2 * np.pi))
        env = np.sin(np.pi * np.arange(dur) / dur) ** 2
        out[pos:pos + dur] += seg * env * rng.uniform(0.3, 1.0)
        pos += dur
        if rng.uniform() < 0.4:  # fricative
            fd = min(int(rng.uniform(0.04, 0.1) * fs), n - pos)
            b, a = scipy.signal.butter(4, min(0.9, 3000 / (fs / 2)), "high")
            fr = scipy.signal.lfilter(b, a, rng.standard_normal(fd)) * 0.15
            out[pos:pos + fd] += fr * np.hanning(fd)
            pos += fd
        pos += int(rng.uniform(0.02, 0.25) * fs)  # pause
    out += 1e-5 * rng.standard_normal(n)  # sensor floor, so silence is not exact zeros
    return (0.5 * out / np.max(np.abs(out))).astype(np.float32)


def at_snr(rng, s, noise, snr_db):
    noise = noise * np.sqrt(np.sum(s.astype(np.float64) ** 2) / np.sum(noise ** 2) / 10 ** (snr_db / 10))
    return (s + noise).astype(np.float32)


def write(name, fs, x):
    scipy.io.wavfile.write(os.path.join(DATA, name), fs, np.asarray(x, dtype=np.float32))


def main():
    os.makedirs(DATA, exist_ok=True)
    rng = np.random.default_rng(20261213)
    pairs = []

    def add(name, ref_file, fs, s, y, with_sdr=True):
        deg_file = name + ".wav"
        write(deg_file, fs, y)
        s64 = s.astype(np.float64)
        y64 = np.asarray(y, np.float32).astype(np.float64)
        entry = {"name": name, "ref": ref_file, "deg": deg_file, "rate": fs,
                 "stoi": stoi(s64, y64, fs), "estoi": stoi(s64, y64, fs, True), "si_sdr": si_sdr(s64, y64)}
        if with_sdr:
            entry["sdr"] = sdr(s64, y64)
        pairs.append(entry)
        print(entry)

    # 16 kHz family
    fs = 16000
    s = speech_like(rng, fs, 2.0)
    write("clean16k.wav", fs, s)
    for snr in (-5, 0, 5, 10, 20):
        add("white_snr%+d_16k" % snr, "clean16k.wav", fs, s, at_snr(rng, s, rng.standard_normal(len(s)), snr))
    babble = speech_like(rng, fs, 2.0).astype(np.float64) + speech_like(rng, fs, 2.0)
    add("babble_snr0_16k", "clean16k.wav", fs, s, at_snr(rng, s, babble, 0))
    b, a = scipy.signal.butter(6, 2000 / (fs / 2))
    add("lowpass2k_16k", "clean16k.wav", fs, s, scipy.signal.lfilter(b, a, s).astype(np.float32))
    b, a = scipy.signal.butter(4, 1000 / (fs / 2), "high")
    add("highpass1k_snr10_16k", "clean16k.wav", fs, s,
        at_snr(rng, scipy.signal.lfilter(b, a, s).astype(np.float32), rng.standard_normal(len(s)), 10))
    fir = rng.standard_normal(48) * np.exp(-np.arange(48) / 8.0)
    add("fir48_snr15_16k", "clean16k.wav", fs, s,
        at_snr(rng, (np.convolve(s, fir)[:len(s)] * 0.3).astype(np.float32), rng.standard_normal(len(s)), 15))
    ir = rng.standard_normal(4000) * np.exp(-np.arange(4000) / 800.0)
    ir[0] = 4.0
    rev = np.convolve(s, ir)[:len(s)]
    add("reverb_16k", "clean16k.wav", fs, s, (rev * 0.5 / np.max(np.abs(rev))).astype(np.float32))
    d = np.zeros(len(s), np.float32)
    d[100:] = s[:-100]
    add("delay100_16k", "clean16k.wav", fs, s, d)
    d = np.zeros(len(s), np.float32)
    d[700:] = s[:-700]
    add("delay700_16k", "clean16k.wav", fs, s, d)
    add("clipped_16k", "clean16k.wav", fs, s, np.clip(s * 4, -0.5, 0.5).astype(np.float32))
    gate = s.copy()
    gate[8000:16000] = 0
    add("dropout_16k", "clean16k.wav", fs, s, at_snr(rng, gate, rng.standard_normal(len(s)), 25))

    # 8 kHz (5/4 resampler), 10 kHz (no resampling), 48 kHz (5/24)
    for fs, secs in ((8000, 2.0), (10000, 2.0), (48000, 1.0)):
        s = speech_like(rng, fs, secs)
        ref = "clean%dk.wav" % (fs // 1000)
        write(ref, fs, s)
        add("white_snr5_%dk" % (fs // 1000), ref, fs, s, at_snr(rng, s, rng.standard_normal(len(s)), 5))
        b, a = scipy.signal.butter(6, 1500 / (fs / 2))
        add("lowpass1500_snr20_%dk" % (fs // 1000), ref, fs, s,
            at_snr(rng, scipy.signal.lfilter(b, a, s).astype(np.float32), rng.standard_normal(len(s)), 20))

    # The resampler on its own: clean16k.wav through pystoi's resample_oct to 10 kHz.
    rate, s16 = scipy.io.wavfile.read(os.path.join(DATA, "clean16k.wav"))
    r = resample_oct(s16.astype(np.float64), 5, 8)
    write("clean16k_to_10k.wav", 10000, r)
    rate8, s8 = scipy.io.wavfile.read(os.path.join(DATA, "clean8k.wav"))
    r8 = resample_oct(s8.astype(np.float64), 5, 4)
    write("clean8k_to_10k.wav", 10000, r8)
    h = resample_window_oct(5, 8)
    h = h / np.sum(h)
    expected = {
        "generator": "tests/metrics/make_reference_vectors.py",
        "numpy": np.__version__, "scipy": scipy.__version__, "mir_eval": mir_eval.__version__,
        "pairs": pairs,
        "resample": [{"input": "clean16k.wav", "output": "clean16k_to_10k.wav", "p": 5, "q": 8,
                      "max_abs": float(np.max(np.abs(r))), "length": len(r)},
                     {"input": "clean8k.wav", "output": "clean8k_to_10k.wav", "p": 5, "q": 4,
                      "max_abs": float(np.max(np.abs(r8))), "length": len(r8)}],
        "filter_5_8": {"length": len(h), "center": float(h[len(h) // 2]), "first": float(h[0]),
                       "sum_abs": float(np.sum(np.abs(h)))},
    }
    with open(os.path.join(DATA, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)


if __name__ == "__main__":
    main()
