"""Stage 1, data: from motion capture files to cached training windows on our skeleton.

Readers (`bvh`, `asfamc`, over `textfile`, all returning `source.SourceMotion`), the skeleton kinds
table (`kinds`), retargeting (`retarget`), resampling to 30 Hz (`resample`), which clips a folder
holds and their split (`catalog`), the window cache (`dataset`), re-deriving skeleton.json
(`skeleton_fit`) and checking the retargeting (`bone_check`, `data_check`, `stick_figures`).
Imports only `core`."""
