"""Online signal analysis: cycle amplitudes, frequency, growth rate, onset state machine."""
