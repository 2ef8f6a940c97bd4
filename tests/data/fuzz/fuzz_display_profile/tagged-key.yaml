display_profile: 1
screen: {width_cm: 59.8, !esolution: [2560, 1440]}
response: {model: srgb}
