; Tabletop rearrangement for a Fetch arm (torso + 7 joints), after PDDLStream's
; pick-and-place domains. Values (poses, grasps, configurations, trajectories) come
; from the streams in stream.pddl; collisions with movable objects are derived from
; the collision tests, so a pose or trajectory is unsafe only where a test failed.
(define (domain fetch-tabletop)
  (:requirements :strips :equality :derived-predicates :negative-preconditions)
  (:predicates
    ; static, from the scene or certified by streams
    (Graspable ?o) (Surface ?s) (Single ?s) (Stackable ?o ?s) (Support ?o ?s) (Point ?r)
    (Pose ?o ?p) (Grasp ?o ?g) (Conf ?q) (Traj ?t)
    (Supported ?o ?p ?s) (SupportedBy ?o ?p ?o2 ?p2) (NearPose ?o ?p ?r)
    (Kin ?o ?p ?g ?q ?t) (GraspConf ?q ?o ?g)
    (FreeMotion ?q1 ?t ?q2) (HoldingMotion ?q1 ?t ?q2 ?o ?g)
    (CFreePosePose ?o ?p ?o2 ?p2) (CFreeTrajPose ?t ?o2 ?p2)
    ; fluents
    (AtPose ?o ?p) (AtGrasp ?o ?g) (HandEmpty) (AtConf ?q) (CanMove)
    ; derived
    (On ?o ?s) (Holding ?o) (Near ?o ?r) (Covered ?o) (Resting ?o ?p) (Taken ?o ?p)
    (UnsafePose ?o ?p) (UnsafeTraj ?t))

  (:action move_free
    :parameters (?q1 ?q2 ?t)
    :precondition (and (FreeMotion ?q1 ?t ?q2) (AtConf ?q1) (HandEmpty) (CanMove)
                       (not (UnsafeTraj ?t)))
    :effect (and (AtConf ?q2) (not (AtConf ?q1)) (not (CanMove))))

  (:action move_holding
    :parameters (?q1 ?q2 ?o ?g ?t)
    :precondition (and (HoldingMotion ?q1 ?t ?q2 ?o ?g) (AtConf ?q1) (AtGrasp ?o ?g) (CanMove)
                       (not (UnsafeTraj ?t)))
    :effect (and (AtConf ?q2) (not (AtConf ?q1)) (not (CanMove))))

  (:action pick
    :parameters (?o ?p ?g ?q ?t)
    :precondition (and (Kin ?o ?p ?g ?q ?t) (AtPose ?o ?p) (HandEmpty) (AtConf ?q)
                       (not (Covered ?o)) (not (UnsafeTraj ?t)))
    :effect (and (AtGrasp ?o ?g) (CanMove) (not (AtPose ?o ?p)) (not (HandEmpty))))

  (:action place
    :parameters (?o ?p ?g ?q ?t)
    :precondition (and (Kin ?o ?p ?g ?q ?t) (AtGrasp ?o ?g) (AtConf ?q) (Resting ?o ?p)
                       (not (UnsafePose ?o ?p)) (not (Taken ?o ?p)) (not (UnsafeTraj ?t)))
    :effect (and (AtPose ?o ?p) (HandEmpty) (CanMove) (not (AtGrasp ?o ?g))))

  (:derived (On ?o ?s)
    (or (exists (?p) (and (Supported ?o ?p ?s) (AtPose ?o ?p)))
        (exists (?p ?p2) (and (SupportedBy ?o ?p ?s ?p2) (AtPose ?o ?p) (AtPose ?s ?p2)))))
  ; Something rests on ?o: lifting ?o would carry or topple it.
  (:derived (Covered ?o)
    (exists (?o2 ?p2 ?p) (and (SupportedBy ?o2 ?p2 ?o ?p) (AtPose ?o2 ?p2) (AtPose ?o ?p))))
  ; ?p has its support: a surface, or the object it stacks on standing where it was sampled.
  ; A surface that is a single point holds one object: another standing there takes it.
  (:derived (Taken ?o ?p)
    (exists (?s ?o2 ?p2) (and (Single ?s) (Supported ?o ?p ?s) (Supported ?o2 ?p2 ?s)
                              (AtPose ?o2 ?p2) (not (= ?o ?o2)))))
  (:derived (Resting ?o ?p)
    (or (exists (?s) (Supported ?o ?p ?s))
        (exists (?r) (NearPose ?o ?p ?r))
        (exists (?o2 ?p2) (and (SupportedBy ?o ?p ?o2 ?p2) (AtPose ?o2 ?p2)))))
  (:derived (Holding ?o)
    (exists (?g) (and (Grasp ?o ?g) (AtGrasp ?o ?g))))
  (:derived (Near ?o ?r)
    (exists (?p) (and (NearPose ?o ?p ?r) (AtPose ?o ?p))))
  (:derived (UnsafePose ?o ?p)
    (exists (?o2 ?p2) (and (Pose ?o ?p) (Pose ?o2 ?p2) (not (= ?o ?o2))
                           (not (CFreePosePose ?o ?p ?o2 ?p2)) (AtPose ?o2 ?p2))))
  (:derived (UnsafeTraj ?t)
    (exists (?o2 ?p2) (and (Traj ?t) (Pose ?o2 ?p2)
                           (not (CFreeTrajPose ?t ?o2 ?p2)) (AtPose ?o2 ?p2))))
)
