# The workers: interchangeable replicas, each with the id of its pod (ramone-worker-<hash>-<x>),
# all with the one pool identity ramone-worker from the Secret ramone-certs-worker, which may
# read only the tasks of ids ramone-worker-* (make-certs --pool ramone-worker). Discovery goes
# to the coordinator's headless Service; the init container waits until its name resolves,
# because Cyclone DDS resolves its peers once, when it starts. Set replicas and the Job's
# --min-workers together.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ramone-worker
  namespace: ramone-tune
  labels:
    app.kubernetes.io/name: ramone-tune
    app.kubernetes.io/component: worker
spec:
  replicas: 4
  selector:
    matchLabels:
      app.kubernetes.io/name: ramone-tune
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ramone-tune
        app.kubernetes.io/component: worker
    spec:
      # ramone-worker finishes the evaluations it runs on SIGTERM, then leaves cleanly.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      initContainers:
        - name: wait-for-coordinator
          image: ramone-tune:0.1.0
          imagePullPolicy: IfNotPresent
          command:
            - sh
            - -c
            - until getent hosts ramone-coordinator.ramone-tune.svc.cluster.local; do sleep 1; done
      containers:
        - name: worker
          image: ramone-tune:0.1.0
          imagePullPolicy: IfNotPresent
          args:
            - worker
            - --backend
            - sim
            - --job
            - quick-sweep
            - --domain
            - "0"
            - --id
            - $(POD_NAME)
          env:
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            - name: CYCLONEDDS_URI
              value: file:///etc/ramone-tune/config/cluster.xml,file:///etc/ramone-tune/config/secure.xml
            - name: RAMONE_DDS_INTERFACE
              value: eth0
            - name: RAMONE_DDS_PEER
              value: ramone-coordinator.ramone-tune.svc.cluster.local
            - name: RAMONE_DDS_CERTS
              value: /etc/ramone-tune/certs
            - name: RAMONE_DDS_IDENTITY
              value: ramone-worker
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
          volumeMounts:
            - name: config
              mountPath: /etc/ramone-tune/config
              readOnly: true
            - name: certs
              mountPath: /etc/ramone-tune/certs
              readOnly: true
      volumes:
        - name: config
          configMap:
            name: ramone-config
        - name: certs
          secret:
            secretName: ramone-certs-worker
            defaultMode: 0440  # group: fsGroup below
