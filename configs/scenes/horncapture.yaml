# A sustained car horn, louder than the talker, beside it: the case the classification loop is
# for. Car-alarm honks of 1–4 s, 0.3–1.5 s apart, +6 dB re the target talker, at 90°, no
# interfering talker. A localizer that keeps a short history (the reference's 15 DOAs) locks on
# the horn while it sounds; masking the horn's frequencies (FrequencySelection) lets it find the
# talker again. Same room and array as `paper`. Evaluation voice: ru.
description: target talker at 0°, sustained car horn (1-4 s honks, +6 dB) at 90°; RT60 0.25 s; 30 s x 4
seed: 3
duration_s: 30
repeat: 4
array: aira3
array_position: [2.45, 2.05, 1.2]
room:
  size: [5.2, 4.3, 2.8]
  rt60: 0.25
noise:
  sensor_snr_db: 40
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2, height: 0.0, level_db: 0}
  - {id: horn, role: interferer, class: car_horn, honk_s: [1, 4], azimuth: 90, distance: 1.5, height: 0.0, level_db: 6}
