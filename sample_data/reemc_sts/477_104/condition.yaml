# Determined from the data (docs/protocols.md, "The two REEM-C trials"): P1, chair at 115 % of knee height.
protocol: sts_chair_height
chair_height_pct: 115
foot_position_pct: 25
repetition: 1
