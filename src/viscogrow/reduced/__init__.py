"""Mesh-free reduced models: scenes whose answer is a system of ODEs.

- :mod:`.channel`: the two stress ODEs of the frictionless channel;
- :mod:`.wrinkle`: the m_xx, m_yy, Y_k system of the wrinkling layer;
- :mod:`.pore`: the SI's 1-D ansatz for the Navier-slip pore (derived in
  :mod:`.pore_derivation`).
"""
