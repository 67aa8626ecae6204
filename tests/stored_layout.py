"""Reading a recording's stored layout back (Rerun's chunk reader): the blueprint's
views and time panel, and colours as the file packs them."""

from __future__ import annotations

from pathlib import Path

import rerun.chunk as rrc


def rgba(packed: int) -> tuple[int, int, int, int]:
    """A colour as Rerun stores it (0xRRGGBBAA) as (r, g, b, a)."""
    return tuple((packed >> shift) & 0xFF for shift in (24, 16, 8, 0))


def stored_blueprint(path: str | Path, application_id: str | None = None) -> dict:
    """The blueprint in ``path`` (of ``application_id``, when the file holds several
    applications' recordings): views (display name -> kind, origin), the time panel's
    fields, the 3D views' eye controls, the side panels' states (entity -> a
    rerun.blueprint.components.PanelState value) and each container's row shares by the
    display names of the views it holds."""
    reader = rrc.RrdReader(Path(path))
    stores = [s for s in reader.blueprints()
              if application_id is None or s.application_id == application_id]
    assert len(stores) == 1, f"{len(stores)} blueprints in {path}"
    views, time_panel, eyes, panels, ids, containers = {}, {}, {}, {}, {}, []
    for chunk in reader.stream(store=stores[0]):
        batch = chunk.to_record_batch()
        values = {n.split(":", 1)[1]: batch.column(n).to_pylist()[-1][0]
                  for n in batch.schema.names if ":" in n and not n.startswith("rerun.")}
        if "display_name" in values:
            views[values["display_name"]] = (values["class_identifier"], values["space_origin"])
            ids[chunk.entity_path.lstrip("/")] = values["display_name"]
        elif chunk.entity_path == "/time_panel":
            time_panel.update(values)
        elif chunk.entity_path in ("/blueprint_panel", "/selection_panel"):
            panels[chunk.entity_path.lstrip("/")] = values["state"]
        elif chunk.entity_path.endswith("/EyeControls3D"):
            eyes[chunk.entity_path.split("/")[2]] = values
        elif "ContainerBlueprint:contents" in batch.schema.names:
            containers.append((batch.column("ContainerBlueprint:contents").to_pylist()[-1],
                               batch.column("ContainerBlueprint:row_shares").to_pylist()[-1]
                               if "ContainerBlueprint:row_shares" in batch.schema.names else None))
    row_shares = {tuple(ids.get(c, c) for c in contents): shares for contents, shares in containers}
    return {"views": views, "time_panel": time_panel, "eyes": eyes, "panels": panels,
            "row_shares": row_shares}
