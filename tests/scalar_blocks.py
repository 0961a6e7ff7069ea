"""One-state test blocks for the simulation engine's tests (x' = rate(x, w), y = x)."""

from __future__ import annotations

import control as ct

from wingctl.blocks import Block, Signal, define


def scalar_block(name: str, rate) -> Block:
    """A one-state block x' = rate(x, w) with input w and y = x (all of unit 1)."""
    return Block(
        define(
            name,
            inputs=[Signal("w", "1", "input")],
            outputs=[Signal("y", "1", "the state")],
            states=[Signal("x", "1", "state")],
            params={},
            equations=lambda v: ({"x": rate(v.x.x, v.u.w)}, {"y": v.x.x}),
            rest=lambda inputs, outputs: [0.0],
        )
    )


def one_block_loop(blk: Block) -> ct.InterconnectedSystem:
    """The block alone as a loop (input w, output y)."""
    return ct.interconnect(
        [blk], inputs=["w"], outputs=["y"], states=list(blk.state_labels), name=blk.name
    )
