# Determined from the data (docs/protocols.md, "The two REEM-C trials"): P2, ankles at 30 % of knee height.
protocol: sts_foot_position
chair_height_pct: 120
foot_position_pct: 30
repetition: 1
